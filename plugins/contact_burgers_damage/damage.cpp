// Contact plugin `burgers_damage`: the `burgers` contact with a scalar continuum damage D in [0, 1) that
// grows with time under load (Kachanov), for the accelerating late creep and rupture of a damaging
// mortar (the `tertiary_damage` cause of creepdem diagnose). With damage_rate = 0 it is `burgers`
// operation for operation.
//
// Physics: every spring and dashpot of the contact, normal and shear, is scaled by (1 - D), so the
// contact force is F = (1 - D) F_e, where F_e is the force of the undamaged Burger's body at the same
// displacements (the "effective" force; F_e = F/(1 - D) is Kachanov's net-section load). Damage grows as
//   dD/dt = A (|F| / ((1 - D) F_ref))^r = A (|F_e| / F_ref)^r,
// with |F| the magnitude of the whole contact force, sqrt(F_n^2 + |F_s|^2) (compression and tension
// both damage; a separated unbonded contact carries none). At D >= D_crit the contact breaks: status 1
// and zero force (the engine then forgets the history; a bonded pair continues as an unbonded one).
// Tertiary creep follows: under a constant force F the elastic and Kelvin parts grow as 1/(1 - D) and the
// Maxwell dashpot flows at F/(c_m (1 - D)), both accelerating as D -> 1.
//
// Rupture time under a constant force F (derivation): dD/dt = A (F/F_ref)^r (1 - D)^-r, so
//   (1 - D)^r dD = A (F/F_ref)^r dt  =>  [1 - (1 - D)^(r+1)] / (r + 1) = A (F/F_ref)^r t,
// i.e. D(t) = 1 - (1 - t/t_r)^(1/(r+1)) with t_r = 1 / (A (r + 1) (F/F_ref)^r) (D = 1 at t_r), and the
// contact breaks at t_c = t_r [1 - (1 - D_crit)^(r+1)]. The damage law involves F alone, so this holds
// for any spring and dashpot values (the stiffness loss changes the displacement, not the rupture time).
//
// Parameters (SI): the ten of `burgers` (k_mn, c_mn, k_kn, c_kn, k_ms, c_ms, k_ks, c_ks, friction,
// bonded_friction; undamaged values), plus
//   damage_rate  1/s  A, >= 0 (default 0: no damage)
//   F_ref        N    reference force, > 0 (default 1 N)
//   r            1    damage exponent, 0..20 (default 2)
//   D_crit       1    damage at which the contact breaks, 1e-6..0.999999 (default 0.99)
//
// Integration: a uniform scaling of all springs and dashpots leaves the displacement-driven state
// equations of the body unchanged (A and b of burgers_element.hpp are ratios), so the Kelvin and dashpot
// displacements are stepped exactly, as in `burgers`, whatever D does; only the force is scaled. D is
// integrated by the trapezoidal rule on (|F_e|/F_ref)^r between the start (kept in the history) and the
// end of the step: second order; in force control (F fixed, F_e = F/(1-D1)) it is implicit in D1.
// Measured (test_contact_extensions, Maxwell-only contact, constant F, steps of t_r/1987): D within
// 2e-7 of the closed form up to D = 0.5 and 2e-5 up to t = 0.99 t_r; the breaking step ends within one
// step of the closed-form t_c (2e-4 relative for D_crit = 0.5).
// Coulomb slip: the cap friction * F_n applies to the damaged (actual) forces; the end-of-step damage is
// computed from the force before slip (slip within a step changes it by the slip's share of |F_e|).
// stiffness(): the undamaged k_mn, k_ms (the largest, which sets the critical step).
// stored_energy(): (1 - D) times the undamaged springs' energy.
#include "../contact_burgers/burgers_element.hpp"

#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

using creepdem::burgers::Element;

enum P {
  kKmn, kCmn, kKkn, kCkn, kKms, kCms, kKks, kCks, kFriction, kBondedFriction,
  kDamageRate, kFref, kExponent, kDcrit
};
enum H {
  kShear = 0, kShearKelvin = 3, kShearDashpot = 6, kUPrev = 9, kUKelvin = 10, kUDashpot = 11, kOverlap0 = 12,
  kDamage = 13, kEffectiveForce = 14
};

constexpr double kTiny = 1e-300;

Element normal_element(const double* p) { return {p[kKmn], p[kCmn], p[kKkn], p[kCkn]}; }
Element shear_element(const double* p) { return {p[kKms], p[kCms], p[kKks], p[kCks]}; }

// The step operators of one parameter set and dt, cached per thread as in `burgers` (damage does not
// enter them).
struct StepPair {
  double key[9] = {};
  creepdem::burgers::StepOperator normal, shear;
  bool valid = false;
};

const StepPair& step_operators(const double* p, double dt) {
  constexpr size_t kSlots = 16;
  thread_local StepPair cache[kSlots];
  const size_t slot = size_t((uint64_t(reinterpret_cast<uintptr_t>(p)) >> 3) * 0x9E3779B97F4A7C15ull >> 60) % kSlots;
  StepPair& c = cache[slot];
  const double key[9] = {dt, p[kKmn], p[kCmn], p[kKkn], p[kCkn], p[kKms], p[kCms], p[kKks], p[kCks]};
  if (!c.valid || !std::equal(key, key + 9, c.key)) {
    std::copy(key, key + 9, c.key);
    c.normal = creepdem::burgers::make_step(normal_element(p), dt);
    c.shear = creepdem::burgers::make_step(shear_element(p), dt);
    c.valid = true;
  }
  return c;
}

// (|F_e|/F_ref)^r, the damage rate over A.
double damage_drive(const double* p, double fe) { return std::pow(fe / p[kFref], p[kExponent]); }

struct BurgersDamage {
  static constexpr const char* name = "burgers_damage";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Burger's contact with Kachanov damage (springs and dashpots times 1-D): tertiary creep and rupture";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_mn", "N/m", 0, kTiny, 1e15, "normal Maxwell spring (undamaged)", true),
      creepdem::number_param("c_mn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Maxwell dashpot (undamaged; inf: locked)", true),
      creepdem::number_param("k_kn", "N/m", 0, kTiny, 1e15, "normal Kelvin spring (undamaged)", true),
      creepdem::number_param("c_kn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Kelvin dashpot (undamaged; inf: locked)", true),
      creepdem::number_param("k_ms", "N/m", 0, kTiny, 1e15, "shear Maxwell spring (undamaged)", true),
      creepdem::number_param("c_ms", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Maxwell dashpot (undamaged; inf: locked)", true),
      creepdem::number_param("k_ks", "N/m", 0, kTiny, 1e15, "shear Kelvin spring (undamaged)", true),
      creepdem::number_param("c_ks", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Kelvin dashpot (undamaged; inf: locked)", true),
      creepdem::number_param("friction", "1", 0.7, 0.0, creepdem::kUnbounded,
                             "Coulomb friction coefficient (0.7 in Ye et al. 2020; inf: no slip)"),
      creepdem::number_param("bonded_friction", "1", 1.0, 0.0, 1.0,
                             "1: bonded contacts slip at friction*|F_n| (PFC); 0: bonds never slip"),
      creepdem::number_param("damage_rate", "1/s", 0.0, 0.0, creepdem::kUnbounded,
                             "A in dD/dt = A (|F|/((1-D) F_ref))^r (0: no damage)"),
      creepdem::number_param("F_ref", "N", 1.0, kTiny, creepdem::kUnbounded, "reference force of the damage law"),
      creepdem::number_param("r", "1", 2.0, 0.0, 20.0, "damage exponent"),
      creepdem::number_param("D_crit", "1", 0.99, 1e-6, 0.999999, "damage at which the contact breaks"),
  };
  static constexpr creepdem_history_slot history[] = {
      {"shear", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_dashpot", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"u_prev", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_dashpot", "m", CREEPDEM_HISTORY_SCALAR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
      {"damage", "1", CREEPDEM_HISTORY_SCALAR},
      {"effective_force", "N", CREEPDEM_HISTORY_SCALAR},  // |F_e| at the end of the last step
  };

  static std::string check(const double* p) {
    if (p[kBondedFriction] != 0.0 && p[kBondedFriction] != 1.0) return "bonded_friction must be 0 or 1";
    return {};
  }
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKmn], ks = p[kKms]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) {
    h[kOverlap0] = in.bonded ? in.overlap : 0.0;
    h[kUPrev] = 0.0;
    h[kDamage] = 0.0, h[kEffectiveForce] = 0.0;
  }

  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    using namespace creepdem::burgers;
    const Element en = normal_element(p), es = shear_element(p);
    const StepPair& ops = step_operators(p, in.dt);

    // The undamaged body, stepped exactly (the damage does not change its state equations).
    const StepOperator& sn = ops.normal;
    const double u1 = in.overlap - h[kOverlap0];
    double uk = h[kUKelvin], ud = h[kUDashpot];
    advance(en, sn, h[kUPrev], u1, uk, ud);
    double fe_n = force(en, u1, uk, ud);
    if (!in.bonded && fe_n < 0) {  // separated: unloaded recovery this step, as in `burgers`
      uk = h[kUKelvin], ud = h[kUDashpot];
      recover_unloaded(en, in.dt, uk);
      fe_n = 0;
    }
    h[kUPrev] = u1, h[kUKelvin] = uk, h[kUDashpot] = ud;

    const StepOperator& ss = ops.shear;
    double* s = h + kShear;
    double* sk = h + kShearKelvin;
    double* sd = h + kShearDashpot;
    double fe_s[3], fs2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double s0 = s[d], s1 = s0 + in.shear_velocity[d] * in.dt;
      advance(es, ss, s0, s1, sk[d], sd[d]);
      s[d] = s1;
      fe_s[d] = force(es, s1, sk[d], sd[d]);
      fs2 += fe_s[d] * fe_s[d];
    }

    // Damage over the step: trapezoidal rule on A (|F_e|/F_ref)^r.
    double damage = h[kDamage];
    if (p[kDamageRate] > 0) {
      const double fe_end = std::sqrt(fe_n * fe_n + fs2);
      damage += 0.5 * p[kDamageRate] * in.dt * (damage_drive(p, h[kEffectiveForce]) + damage_drive(p, fe_end));
    }
    h[kDamage] = damage;
    if (damage >= p[kDcrit]) {  // rupture: the contact ends now
      out.normal_force = 0;
      for (double& v : out.shear_force) v = 0;
      out.status = 1;
      return;
    }
    const double intact = 1.0 - damage;
    const double fn = intact * fe_n;
    out.normal_force = fn;

    // Coulomb slip on the actual (damaged) shear force; the end-of-step force is affine in the
    // end-of-step displacement with slope intact * k_eff.
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) f[d] = intact * fe_s[d], f2 += f[d] * f[d];
    const double fmax = creepdem::burgers::coulomb_limit(p[kFriction], p[kBondedFriction], in.bonded != 0, fn);
    if (f2 > fmax * fmax) {
      const double scale = fmax / std::sqrt(f2);
      for (int d = 0; d < 3; ++d) {
        const double correction = (f[d] * scale - f[d]) / (intact * ss.k_eff);
        s[d] += correction;
        sk[d] += ss.w[0] * correction;
        sd[d] += ss.w[1] * correction;
        fe_s[d] = force(es, s[d], sk[d], sd[d]);
        f[d] = intact * fe_s[d];
      }
      fs2 = fe_s[0] * fe_s[0] + fe_s[1] * fe_s[1] + fe_s[2] * fe_s[2];
    }
    for (int d = 0; d < 3; ++d) out.shear_force[d] = f[d];
    h[kEffectiveForce] = std::sqrt(fe_n * fe_n + fs2);
    out.status = 0;
  }

  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    double stretch = in.overlap - h[kOverlap0] - h[kUKelvin] - h[kUDashpot];
    if (!in.bonded && stretch < 0) stretch = 0;
    double e = 0.5 * p[kKmn] * stretch * stretch + 0.5 * p[kKkn] * h[kUKelvin] * h[kUKelvin];
    for (int d = 0; d < 3; ++d) {
      const double ss = h[kShear + d] - h[kShearKelvin + d] - h[kShearDashpot + d];
      e += 0.5 * p[kKms] * ss * ss + 0.5 * p[kKks] * h[kShearKelvin + d] * h[kShearKelvin + d];
    }
    return (1.0 - h[kDamage]) * e;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(BurgersDamage)
