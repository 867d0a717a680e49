/* creepdem plugin ABI: the only thing a plugin library and the engine share.
 *
 * Plain C so that a plugin built by another compiler (or in another language) still loads.
 * A plugin library exports exactly one symbol, CREEPDEM_PLUGIN_ENTRY_SYMBOL, returning a pointer to a
 * static creepdem_plugin_info. The loader checks abi_major (must be equal), abi_minor (the plugin's may
 * not be newer than the engine's) and struct_size (must be at least the size the engine knows) before
 * it reads anything else, and refuses the library otherwise.
 *
 * Units: SI everywhere (m, kg, s, N, Pa). A parameter's `unit` string is documentation only.
 *
 * Most plugin authors never touch this file directly: include <creepdem/plugin_helper.hpp> and write an
 * ordinary C++ class.
 */
#ifndef CREEPDEM_PLUGIN_ABI_H
#define CREEPDEM_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define CREEPDEM_ABI_MAJOR 1
#define CREEPDEM_ABI_MINOR 2
#define CREEPDEM_PLUGIN_ENTRY_SYMBOL "creepdem_plugin_entry"

#if defined(_WIN32)
#define CREEPDEM_EXPORT __declspec(dllexport)
#else
#define CREEPDEM_EXPORT __attribute__((visibility("default")))
#endif

typedef enum creepdem_plugin_kind {
  CREEPDEM_KIND_CONTACT = 1, /* a contact law: forces from contact geometry and history */
  CREEPDEM_KIND_STAGE = 2    /* a pipeline stage: acts on the specimen through the host API */
} creepdem_plugin_kind;

typedef enum creepdem_param_type {
  CREEPDEM_PARAM_NUMBER = 0, /* a real number in SI units, range-checked */
  CREEPDEM_PARAM_TEXT = 1    /* a string (a file name, a plugin name, a YAML fragment) */
} creepdem_param_type;

/* One parameter, validated by the engine before the plugin ever sees it. */
typedef struct creepdem_param_spec {
  const char* name;      /* key in pipeline files, e.g. "k_mn" */
  int type;              /* creepdem_param_type */
  const char* unit;      /* SI unit, e.g. "N/m"; "1" for dimensionless */
  double default_value;  /* used when the key is absent and required == 0 */
  double min_value;      /* inclusive lower bound */
  double max_value;      /* inclusive upper bound (use HUGE_VAL for none) */
  int required;          /* 1: no default, the user must give a value */
  const char* doc;       /* one line of documentation */
  const char* default_text; /* default of a TEXT parameter (NULL: none) */
} creepdem_param_spec;

/* Per-contact history a contact law keeps. Tangent vectors are 3 doubles each and are rotated by the
 * engine into the current tangent plane before every call (so laws stay objective under rigid rotation). */
typedef enum creepdem_history_kind {
  CREEPDEM_HISTORY_SCALAR = 1,
  CREEPDEM_HISTORY_TANGENT_VECTOR = 2
} creepdem_history_kind;

typedef struct creepdem_history_slot {
  const char* name;
  const char* unit;
  int kind; /* creepdem_history_kind */
} creepdem_history_slot;

/* What the engine tells a contact law about one contact over one step. */
typedef struct creepdem_contact_input {
  double dt;                /* s, the step */
  double overlap;           /* m, r_i + r_j - distance (> 0 when the spheres interpenetrate) */
  double overlap_rate;      /* m/s, d(overlap)/dt (> 0 approaching) */
  double normal[3];         /* unit normal from i to j */
  double shear_velocity[3]; /* m/s, tangential velocity of j relative to i at the contact point */
  double radius_i;          /* m */
  double radius_j;          /* m (0 for a wall) */
  double mass_eff;          /* kg, m_i m_j / (m_i + m_j) (m_i for a wall) */
  int bonded;               /* 1 when the contact carries tension (binder) */
  int phase_pair;           /* engine's phase-pair code, informational */
} creepdem_contact_input;

/* What a contact law returns. Forces act on particle i; the engine applies the opposite to j. */
typedef struct creepdem_contact_output {
  double normal_force;   /* N, > 0 repulsive (compression), < 0 tension (bonded only) */
  double shear_force[3]; /* N, tangential force on i (along the shear displacement of j relative to i) */
  int status;            /* 0: keep the contact; 1: the bond broke / the contact ends now */
} creepdem_contact_output;

/* ABI 1.2: a run of contacts as arrays, lane c of each array being contact c (a structure of arrays), so that a
 * law can compute several contacts at once in the processor's vector lanes. The input is that of
 * creepdem_contact_input (phase_pair excepted), one array per field and per component. */
typedef struct creepdem_contact_lanes {
  int count;   /* contacts in the call */
  double dt;   /* s, the step (the same for all) */
  /* Contact c's parameters start at param_table + param_index[c] * param_count (the model's parameter sets,
   * in the order of params_spec). shared_params is not NULL when every contact of the call has that one set. */
  const double* param_table;
  const uint32_t* param_index;
  int param_count;
  const double* shared_params;
  const double *overlap, *overlap_rate;                        /* m, m/s */
  const double *normal_x, *normal_y, *normal_z;                /* unit normal from i to j */
  const double *shear_velocity_x, *shear_velocity_y, *shear_velocity_z; /* m/s */
  const double *radius_i, *radius_j, *mass_eff;                /* m, m, kg */
  const double* bonded;                                        /* 1.0 when the contact carries tension, else 0.0 */
  /* History value s of contact c (the order of history_slots, a tangent vector taking 3 values) is
   * history[s * history_stride + c], read and written by the law; tangent vectors turned by the engine first. */
  double* history;
  int history_stride;
  /* Output, forces on i as in creepdem_contact_output: the law writes every contact's forces; status is zeroed
   * by the engine (the law sets 1 where a contact ends). */
  double *normal_force, *shear_force_x, *shear_force_y, *shear_force_z;
  int* status;
} creepdem_contact_lanes;

/* A contact law. `params` is an array in the order of `params_spec`, already validated. */
typedef struct creepdem_contact_vtable {
  int history_slot_count;
  const creepdem_history_slot* history_slots;
  /* Cross-parameter checks beyond per-key ranges. Returns 0 when fine, else writes a message. */
  int (*check_params)(const double* params, char* err, size_t err_len);
  /* Sets the history of a new contact (history has history_size() doubles, zeroed by the engine). */
  void (*init_history)(const double* params, const creepdem_contact_input* in, double* history);
  /* Advances the history over in->dt and returns the forces at the end of the step. */
  void (*compute)(const double* params, const creepdem_contact_input* in, double* history,
                  creepdem_contact_output* out);
  /* Instantaneous normal and shear stiffness (N/m) from the parameters alone: sets the critical time
   * step, the servo gain and mass scaling. */
  void (*stiffness)(const double* params, double* k_normal, double* k_shear);
  /* Elastic energy stored in the contact (J), used for energy checks; may be NULL. */
  double (*stored_energy)(const double* params, const creepdem_contact_input* in, const double* history);
  /* ABI 1.1 (read only from plugins that declare abi_minor >= 1): `compute` for `count` contacts at once,
   * contact c with params[c], in[c], history[c] and out[c] (out zeroed by the engine), so that the call is
   * paid once per block of contacts instead of once per contact. Must give exactly what `compute` gives;
   * may be NULL, and the engine then calls `compute` for each contact. */
  void (*compute_batch)(const double* const* params, const creepdem_contact_input* in, double* const* history,
                        creepdem_contact_output* out, int count);
  /* ABI 1.2 (read only from plugins that declare abi_minor >= 2): `compute` for a run of contacts given as arrays
   * (creepdem_contact_lanes), for a law written to work on several contacts at once. Must give exactly what
   * `compute` gives, to the bit; may be NULL, and the engine then calls compute_batch. */
  void (*compute_lanes)(const creepdem_contact_lanes* lanes);
} creepdem_contact_vtable;

struct creepdem_host_api; /* defined in stage_abi.h: what a stage may do to the specimen */

/* A pipeline stage. `numbers[i]` holds parameter i when it is a NUMBER, `texts[i]` when it is TEXT
 * (both arrays have param_count entries). The host API (stage_abi.h) is how it acts on the specimen. */
typedef struct creepdem_stage_vtable {
  const char* reads;  /* comma-separated names of state it needs, e.g. "particles,contacts" */
  const char* writes; /* comma-separated names of state it provides */
  int (*run)(const double* numbers, const char* const* texts, const struct creepdem_host_api* host,
             void* host_handle, char* err, size_t err_len);
} creepdem_stage_vtable;

typedef struct creepdem_plugin_info {
  uint32_t abi_major;
  uint32_t abi_minor;
  uint32_t struct_size; /* sizeof(creepdem_plugin_info) as the plugin was compiled */
  int kind;             /* creepdem_plugin_kind */
  const char* name;     /* key in pipeline files, e.g. "burgers" */
  const char* version;  /* the plugin's own version, e.g. "1.0.0" */
  const char* summary;  /* one line */
  int param_count;
  const creepdem_param_spec* params;
  const creepdem_contact_vtable* contact; /* non-NULL for CREEPDEM_KIND_CONTACT */
  const creepdem_stage_vtable* stage;     /* non-NULL for CREEPDEM_KIND_STAGE */
} creepdem_plugin_info;

typedef const creepdem_plugin_info* (*creepdem_plugin_entry_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* CREEPDEM_PLUGIN_ABI_H */
