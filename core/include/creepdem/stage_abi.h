/* creepdem stage host API: what a stage plugin may do to the specimen, as a table of C functions.
 *
 * A stage's run() receives `host` (this table) and an opaque `h` to pass back on every call. All values are SI.
 * Functions that can fail return 0 on success and non-zero on failure, with the reason available from
 * host->last_error(h). Pointers to arrays stay valid until the next call that adds or removes particles,
 * contacts or walls (or runs steps).
 *
 * Stages share results through named values on a blackboard (set_array / get_array), e.g. the gradation
 * stage writes "coarse_sizes" and the clump stage reads it; a stage's `reads`/`writes` strings name the
 * state it needs and provides so the runner can check the chain before anything runs.
 */
#ifndef CREEPDEM_STAGE_ABI_H
#define CREEPDEM_STAGE_ABI_H

#include <creepdem/plugin_abi.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct creepdem_wall_state {
  double point[3], normal[3], velocity[3];
  double force[3];   /* force of the particles on the wall, N */
  double stiffness;  /* summed instantaneous normal stiffness of its contacts, N/m */
  int enabled;
} creepdem_wall_state;

typedef struct creepdem_host_api {
  uint32_t abi_major, abi_minor, struct_size;

  /* --- messages, progress, randomness ------------------------------------------------------------ */
  const char* (*last_error)(void* h);
  void (*log)(void* h, const char* message);                  /* one line into the run log */
  void (*progress)(void* h, double fraction, const char* what); /* 0..1; shown with ETA on a terminal */
  double (*random_uniform)(void* h);                          /* [0, 1), from the run's seeded stream */
  int (*interrupted)(void* h);                                /* 1 when the user asked to stop */
  const char* (*output_dir)(void* h);
  double (*temperature_c)(void* h);                           /* the run's test temperature, deg C */

  /* --- the blackboard --------------------------------------------------------------------------- */
  int (*set_array)(void* h, const char* key, const double* values, size_t n);
  const double* (*get_array)(void* h, const char* key, size_t* n); /* NULL when absent */
  int (*set_text)(void* h, const char* key, const char* value);
  const char* (*get_text)(void* h, const char* key);                /* NULL when absent */

  /* --- particles (structure of arrays; positions etc. are 3 doubles per particle) ------------------ */
  size_t (*particle_count)(void* h);
  int32_t (*add_sphere)(void* h, const double pos[3], double radius, double density, int phase, int32_t group);
  int (*remove_particles)(void* h, const uint8_t* remove_flags); /* one flag per particle; clumps whole */
  double* (*positions)(void* h);
  double* (*velocities)(void* h);
  double* (*radii)(void* h);   /* writable: radius expansion during packing */
  const double* (*masses)(void* h);
  const uint8_t* (*phases)(void* h);
  int32_t* (*groups)(void* h);
  const int32_t* (*clump_ids)(void* h);
  uint8_t* (*fixed_flags)(void* h);
  int32_t (*add_clump)(void* h, const int32_t* members, size_t n, double density);
  size_t (*clump_count)(void* h);
  int (*set_density)(void* h, double density_kg_m3, int phase); /* recompute masses of a phase's free spheres */

  /* --- walls ----------------------------------------------------------------------------------- */
  int (*add_wall)(void* h, const char* name, const double point[3], const double normal[3]); /* returns index */
  int (*find_wall)(void* h, const char* name);                                                  /* -1 if none */
  int (*get_wall)(void* h, int wall, creepdem_wall_state* out);
  int (*set_wall_velocity)(void* h, int wall, const double velocity[3]);
  int (*set_wall_point)(void* h, int wall, const double point[3]);
  int (*set_wall_enabled)(void* h, int wall, int enabled);
  /* Servo the wall to a compressive normal stress (Pa) over `area` (m^2); target <= 0 switches it off. */
  int (*set_wall_servo)(void* h, int wall, double target_stress, double area, double relaxation, double max_speed);

  /* --- contact models -------------------------------------------------------------------------- */
  /* Creates a contact model from a contact plugin, validating keys/values against its schema.
   * Returns the model index (>= 0) or -1 (see last_error). */
  int (*add_contact_model)(void* h, const char* plugin, size_t n, const char* const* keys, const double* values);
  int (*model_param_count)(void* h, int model);
  int (*model_param_index)(void* h, int model, const char* name);
  int (*get_model_params)(void* h, int model, uint32_t set, double* out); /* model_param_count values */
  int64_t (*add_param_set)(void* h, int model, const double* values);  /* new set index, -1 on error */
  int (*assign_contacts)(void* h, int phase_a, int phase_b, int model, uint32_t set);
  int (*assign_wall_contacts)(void* h, int phase, int model, uint32_t set);

  /* --- the pair list (contacts are its active entries) -------------------------------------------- */
  size_t (*pair_count)(void* h);          /* refreshes the list and the forces first */
  const int32_t* (*pair_i)(void* h);
  const int32_t* (*pair_j)(void* h);      /* < 0: wall -j-1 */
  const uint8_t* (*pair_flags)(void* h);  /* bit 1 active, bit 2 bonded */
  const uint16_t* (*pair_model)(void* h);
  uint32_t* (*pair_param_set)(void* h);   /* writable: per-contact parameter sets (heterogeneity) */
  const double* (*pair_normal_force)(void* h);
  size_t (*bond_current_contacts)(void* h);
  void (*reassign_contact_models)(void* h);

  /* --- time stepping ---------------------------------------------------------------------------- */
  double (*get_timestep)(void* h);
  int (*set_timestep)(void* h, double dt);
  double (*critical_timestep)(void* h);
  int (*scale_masses)(void* h, double factor);
  double (*mass_scale)(void* h);
  int (*set_local_damping)(void* h, double alpha);
  int (*set_gravity)(void* h, const double g[3]);
  double (*time)(void* h);
  int (*set_time)(void* h, double t);
  /* Runs n steps; returns non-zero on a numerical fault or an interrupt (see last_error). */
  int (*run_steps)(void* h, uint64_t n);
  double (*kinetic_energy)(void* h);
  double (*stored_energy)(void* h);
  size_t (*active_contact_count)(void* h);

  /* --- results ---------------------------------------------------------------------------------- */
  int (*set_result)(void* h, const char* key, double value);         /* into summary.json */
  int (*set_result_text)(void* h, const char* key, const char* value);
  /* One row of curves.csv: curve name, time s, applied stress MPa, temperature C, strain (compressive > 0). */
  int (*add_curve_row)(void* h, const char* curve, double time_s, double stress_mpa, double temperature_c,
                       double strain);
  /* A named time-series column (registered on first use) for the HDF5 results; call once per sample time
   * with the same names each time. */
  int (*record)(void* h, size_t n, const char* const* names, const char* const* units, const double* values);
  int (*snapshot)(void* h, const char* label); /* HDF5 + VTK snapshot of particles and contacts now */

  /* --- quasi-static creep (core/include/creepdem/quasi_static.hpp) ---------------------------------- */
  /* Advances time by dt in static equilibrium, with `wall` pushed by a compressive stress (Pa) over `area`
   * (m^2) and every other wall held (or moved at its prescribed velocity). stats (may be NULL) receives
   * [conjugate-gradient iterations, max out-of-balance force after the step (N), contacts released]. */
  int (*quasi_static_step)(void* h, double dt, int wall, double stress, double area, double* stats);

  /* --- checkpoints inside a long stage (core/include/creepdem/checkpoint.hpp) ------------------------ */
  /* A safe point: the stage has put on the blackboard everything it needs to continue from here, and the host
   * may write a checkpoint now (at most every --checkpoint-interval seconds of wall time). A resumed run
   * starts the stage again with that blackboard: the stage finds its state there and continues. The host drops
   * its solver caches at every safe point, written or not, so results never depend on when checkpoints were
   * written. Newer than the rest of the table: check struct_size before calling. */
  int (*checkpoint)(void* h);

  /* --- ABI 1.1 (check struct_size before calling: CREEPDEM_HOST_HAS in stage_helper.hpp) ------------ */
  /* Stops every clump: its velocity and spin, and its members', to zero (free spheres are stopped through
   * `velocities`; a clump's motion lives on the body, out of a stage's reach otherwise). */
  int (*stop_clumps)(void* h);
} creepdem_host_api;

#ifdef __cplusplus
}
#endif

#endif /* CREEPDEM_STAGE_ABI_H */
