// Contact plugin `linear`: linear normal and shear springs with Coulomb friction and optional viscous
// damping (LAMMPS' gran/hooke/history, PFC's linear model). Used for aggregate-aggregate contacts
// (stiffness from E = 55 GPa, nu = 0.25) and for the Hooke-box benchmark.
//
// Normal: F_n = k_n (overlap - overlap_0) + gamma_n m_eff d(overlap)/dt. overlap_0 is the overlap at the
// moment a bonded contact was made (a bond starts stress-free); 0 for an ordinary contact. An unbonded
// contact never pulls: the elastic part is >= 0, and with limit_damping = 1 the total too.
// Shear: spring on the accumulated tangential displacement, plus gamma_t m_eff v_t, capped at mu |F_n|;
// on slip the spring is reset to the capped force (Cundall-Strack). bonded_friction = 0 lets a bonded contact
// carry any shear (a cemented contact; as in burgers).
#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>

namespace {

enum P { kKn, kKs, kMu, kGammaN, kGammaT, kLimitDamping, kBondedFriction };
enum H { kShear = 0, kOverlap0 = 3 };

struct Linear {
  static constexpr const char* name = "linear";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "linear springs (normal, shear), Coulomb friction, viscous damping";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_n", "N/m", 1e4, 0.0, 1e15, "normal stiffness", true),
      creepdem::number_param("k_s", "N/m", 0.0, 0.0, 1e15, "shear stiffness (0: no shear spring)"),
      creepdem::number_param("friction", "1", 0.5, 0.0, 1e3, "Coulomb friction coefficient mu"),
      creepdem::number_param("gamma_n", "1/s", 0.0, 0.0, 1e12, "normal viscous damping: F = m_eff gamma_n v_n"),
      creepdem::number_param("gamma_t", "1/s", 0.0, 0.0, 1e12, "shear viscous damping: F = m_eff gamma_t v_t"),
      creepdem::number_param("limit_damping", "1", 1.0, 0.0, 1.0,
                             "1: an unbonded contact's total normal force is never tensile (0: as LAMMPS' default)"),
      creepdem::number_param("bonded_friction", "1", 1.0, 0.0, 1.0,
                             "1: bonded contacts slip at friction*|F_n|; 0: bonds never slip"),
  };
  static constexpr creepdem_history_slot history[] = {
      {"shear_displacement", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
  };

  static std::string check(const double* p) {
    if (p[kLimitDamping] != 0.0 && p[kLimitDamping] != 1.0) return "limit_damping must be 0 or 1";
    if (p[kBondedFriction] != 0.0 && p[kBondedFriction] != 1.0) return "bonded_friction must be 0 or 1";
    return {};
  }
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKn], ks = p[kKs]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) {
    h[kOverlap0] = in.bonded ? in.overlap : 0.0;
  }
  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    const double elastic = p[kKn] * (in.overlap - h[kOverlap0]);
    double fn = elastic + p[kGammaN] * in.mass_eff * in.overlap_rate;
    if (!in.bonded) {
      if (elastic <= 0) fn = 0;  // an ordinary contact only pushes
      else if (p[kLimitDamping] != 0.0 && fn < 0) fn = 0;
    }
    out.normal_force = fn;
    double* s = h + kShear;
    if (p[kKs] == 0.0 && p[kGammaT] == 0.0) {
      out.shear_force[0] = out.shear_force[1] = out.shear_force[2] = 0;
      return;
    }
    for (int d = 0; d < 3; ++d) s[d] += in.shear_velocity[d] * in.dt;
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      f[d] = p[kKs] * s[d] + p[kGammaT] * in.mass_eff * in.shear_velocity[d];
      f2 += f[d] * f[d];
    }
    const double fmax = p[kMu] * std::abs(fn);
    if (f2 > fmax * fmax && !(in.bonded && p[kBondedFriction] == 0.0)) {
      const double scale = f2 > 0 ? fmax / std::sqrt(f2) : 0.0;
      for (int d = 0; d < 3; ++d) {
        f[d] *= scale;
        // The spring keeps only what the capped force leaves after damping (slip happened).
        s[d] = p[kKs] > 0 ? (f[d] - p[kGammaT] * in.mass_eff * in.shear_velocity[d]) / p[kKs] : 0.0;
      }
    }
    for (int d = 0; d < 3; ++d) out.shear_force[d] = f[d];
  }
  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    const double u = in.overlap - h[kOverlap0];
    const double en = (in.bonded || u > 0) ? 0.5 * p[kKn] * u * u : 0.0;
    const double s2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
    return en + 0.5 * p[kKs] * s2;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(Linear)
