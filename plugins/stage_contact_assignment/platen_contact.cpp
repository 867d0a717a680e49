// Contact plugin `platen`: a particle against a loading platen, seated without preload. A linear spring on the
// overlap gained since the contact was made (its overlap at creation is the zero-force reference, bonded or
// not), which never pulls, plus a linear shear spring with Coulomb friction (as in `linear`).
//
// Why: the specimen stages press the specimen between its walls to reach the packing; when contact_assignment
// re-creates every contact with the test's laws, the particle contacts are bonded at their current overlap
// (stress-free) but ordinary wall contacts would keep the pressing overlaps, i.e. a preload of tens of MPa on
// a stress-free network (15 kN on the top platen of the quick specimen, 0.24 kN being the test load). With this
// law the platens start seated on the end faces as prepared, and only what the test adds is felt. A contact
// made later (a particle reaching the platen) starts at its first, tiny overlap, as any contact does.
// (It lives in the contact_assignment folder because that stage is its only user; it is an ordinary plugin.)
#include <creepdem/plugin_helper.hpp>

#include <cmath>

namespace {

enum P { kKn, kKs, kMu };
enum H { kShear = 0, kOverlap0 = 3 };

struct Platen {
  static constexpr const char* name = "platen";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "platen contact seated without preload: linear springs from the overlap at contact";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_n", "N/m", 1e4, 0.0, 1e15, "normal stiffness", true),
      creepdem::number_param("k_s", "N/m", 0.0, 0.0, 1e15, "shear stiffness (0: frictionless)"),
      creepdem::number_param("friction", "1", 0.5, 0.0, 1e3, "Coulomb friction coefficient"),
  };
  static constexpr creepdem_history_slot history[] = {
      {"shear_displacement", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
  };

  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKn], ks = p[kKs]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) { h[kOverlap0] = in.overlap; }
  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    const double u = in.overlap - h[kOverlap0];
    const double fn = u > 0 ? p[kKn] * u : 0.0;
    out.normal_force = fn;
    double* s = h + kShear;
    if (p[kKs] == 0.0) {
      out.shear_force[0] = out.shear_force[1] = out.shear_force[2] = 0;
      return;
    }
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      s[d] += in.shear_velocity[d] * in.dt;
      f[d] = p[kKs] * s[d];
      f2 += f[d] * f[d];
    }
    const double fmax = p[kMu] * fn;
    if (f2 > fmax * fmax) {
      const double scale = f2 > 0 ? fmax / std::sqrt(f2) : 0.0;
      for (int d = 0; d < 3; ++d) f[d] *= scale, s[d] = f[d] / p[kKs];  // slip: the spring keeps the capped force
    }
    for (int d = 0; d < 3; ++d) out.shear_force[d] = f[d];
  }
  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    const double u = in.overlap - h[kOverlap0];
    const double s2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
    return (u > 0 ? 0.5 * p[kKn] * u * u : 0.0) + 0.5 * p[kKs] * s2;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(Platen)
