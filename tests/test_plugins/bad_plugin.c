/* One source, several deliberately broken plugin libraries for test_plugin_loader: each build defines
 * exactly one BAD_* macro and gets one defect, everything else a valid contact plugin. Plain C, as a
 * plugin from another toolchain would be; the loader must refuse each with a clear message. */
#include <creepdem/plugin_abi.h>

#include <stddef.h>

static int check(const double* params, char* err, size_t err_len) { return 0; }
static void init(const double* params, const creepdem_contact_input* in, double* history) {}
#ifndef BAD_NULL_COMPUTE
static void compute(const double* params, const creepdem_contact_input* in, double* history,
                    creepdem_contact_output* out) {
  out->normal_force = in->overlap > 0 ? params[0] * in->overlap : 0.0;
}
#endif
static void stiffness(const double* params, double* k_normal, double* k_shear) {
  *k_normal = params[0];
  *k_shear = 0.0;
}

static const creepdem_param_spec params[] = {
    {"k_n", CREEPDEM_PARAM_NUMBER, "N/m", 1e4, 0.0, 1e12, 0, "normal stiffness", NULL},
};

static const creepdem_contact_vtable table = {
    0, NULL, check, init,
#ifdef BAD_NULL_COMPUTE
    NULL, /* the defect: no force function */
#else
    compute,
#endif
    stiffness, NULL, NULL, NULL};

static const creepdem_plugin_info info = {
#ifdef BAD_WRONG_MAJOR
    CREEPDEM_ABI_MAJOR + 1, /* the defect: built against a future, incompatible ABI */
#else
    CREEPDEM_ABI_MAJOR,
#endif
#ifdef BAD_NEWER_MINOR
    CREEPDEM_ABI_MINOR + 1, /* the defect: uses features this engine does not know */
#else
    CREEPDEM_ABI_MINOR,
#endif
#ifdef BAD_SMALL_STRUCT
    (uint32_t)offsetof(creepdem_plugin_info, contact), /* the defect: an older, shorter info struct */
#else
    (uint32_t)sizeof(creepdem_plugin_info),
#endif
    CREEPDEM_KIND_CONTACT, PLUGIN_NAME, "0.0.1", "a deliberately broken test plugin", 1, params, &table, NULL};

#ifdef BAD_MISSING_ENTRY
/* the defect: the entry point is misspelt, so the library exports no creepdem_plugin_entry */
CREEPDEM_EXPORT const creepdem_plugin_info* creepdem_plugin_entry_point(void) { return &info; }
#else
CREEPDEM_EXPORT const creepdem_plugin_info* creepdem_plugin_entry(void) { return &info; }
#endif
