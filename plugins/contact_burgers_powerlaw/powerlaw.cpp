// Contact plugin `burgers_powerlaw`: the `burgers` contact with stress-dependent (Norton power-law)
// dashpots, for creep whose compliance depends on the load (the `stress_nonlinearity` cause of
// creepdem diagnose). Everything else (geometry, separation, tension of bonds, Coulomb slip, history
// layout) is the `burgers` contact's; with n_m = n_k = 1 it is `burgers` operation for operation.
//
// Physics: each dashpot flows at du/dt = f (|f|/F_ref)^(n-1) / c, i.e. the viscosity c -> c / (|f|/F_ref)^(n-1),
// with f the force the dashpot carries: the contact force for the Maxwell dashpot (exponent n_m), the
// contact force less the Kelvin spring's for the Kelvin dashpot (exponent n_k). Under a constant force F
// the Maxwell dashpot creeps at (F/F_ref)^(n_m - 1) F / c_m (Norton's law: rate ~ F^n_m), the Kelvin body
// approaches F/k_k with the retardation slowed or sped up by the load. Shear: the same law on the tangent
// vectors, with |f| the magnitude of the vector (isotropic in the tangent plane).
//
// Parameters (SI): the ten of `burgers` (k_mn, c_mn, k_kn, c_kn, k_ms, c_ms, k_ks, c_ks, friction,
// bonded_friction; the c's are now the viscosities at |f| = F_ref), plus
//   F_ref  N      reference force, > 0 (default 1 N)
//   n_m    1      Maxwell dashpot exponent, 1..10 (default 1: linear)
//   n_k    1      Kelvin dashpot exponent, 1..10 (default 1: linear)
// Exponents below 1 (viscosity rising with load) are refused: the secant viscosity would be 0 at f = 0.
//
// Integration (powerlaw_step.hpp): exact linear Burger's steps at frozen secant viscosities, with the
// trapezoidal mean fluidity found by Picard iteration and substeps sized so that (n-1) times the relative
// change of a dashpot force per substep is <= 0.02; second order, error O((n-1) delta^2) of the flow of
// a substep, exact when the dashpot forces are constant (measured: one step within 3e-5 of an RK4
// reference for steps up to 5 retardation times with the forces changing ~100% in the step; constant-
// force Maxwell creep within 2e-10 of the closed form). Unloaded recovery of a separated contact uses
// the closed form of the Norton-Kelvin relaxation. Coulomb slip moves the end-of-step displacement of the
// last substep (the end-of-step force is capped exactly; the states follow the last substep's response).
// Cost: with n = 1 the `burgers` cost (cached step operators); with n > 1 two exact linear steps per
// direction and contact at DEM steps (the viscosities change from contact to contact, nothing is cached),
// 10-15 times a `burgers` call.
// stiffness(): k_mn, k_ms. stored_energy(): the two springs, normal and shear.
#include "powerlaw_step.hpp"

#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

namespace pl = creepdem::burgers_powerlaw;

enum P { kKmn, kCmn, kKkn, kCkn, kKms, kCms, kKks, kCks, kFriction, kBondedFriction, kFref, kNm, kNk };
enum H { kShear = 0, kShearKelvin = 3, kShearDashpot = 6, kUPrev = 9, kUKelvin = 10, kUDashpot = 11, kOverlap0 = 12 };

constexpr double kTiny = 1e-300;

pl::Body normal_body(const double* p) { return {{p[kKmn], p[kCmn], p[kKkn], p[kCkn]}, p[kFref], p[kNm], p[kNk]}; }
pl::Body shear_body(const double* p) { return {{p[kKms], p[kCms], p[kKks], p[kCks]}, p[kFref], p[kNm], p[kNk]}; }

// For linear dashpots (n_m = n_k = 1) the step operators depend on the parameters and dt alone: cached
// per thread as in `burgers`. Nonlinear ones depend on each contact's forces and are made every step.
struct StepPair {
  double key[9] = {};
  creepdem::burgers::StepOperator normal, shear;
  bool valid = false;
};

const StepPair& linear_operators(const double* p, const pl::Body& bn, const pl::Body& bs, double dt) {
  constexpr size_t kSlots = 16;
  thread_local StepPair cache[kSlots];
  const size_t slot = size_t((uint64_t(reinterpret_cast<uintptr_t>(p)) >> 3) * 0x9E3779B97F4A7C15ull >> 60) % kSlots;
  StepPair& c = cache[slot];
  const double key[9] = {dt, p[kKmn], p[kCmn], p[kKkn], p[kCkn], p[kKms], p[kCms], p[kKks], p[kCks]};
  if (!c.valid || !std::equal(key, key + 9, c.key)) {
    std::copy(key, key + 9, c.key);
    c.normal = creepdem::burgers::make_step(bn.linear, dt);
    c.shear = creepdem::burgers::make_step(bs.linear, dt);
    c.valid = true;
  }
  return c;
}

struct BurgersPowerlaw {
  static constexpr const char* name = "burgers_powerlaw";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Burger's contact with Norton power-law dashpots (viscosity c/(|f|/F_ref)^(n-1)), normal and shear";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_mn", "N/m", 0, kTiny, 1e15, "normal Maxwell spring", true),
      creepdem::number_param("c_mn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Maxwell dashpot at |F| = F_ref (inf: locked)", true),
      creepdem::number_param("k_kn", "N/m", 0, kTiny, 1e15, "normal Kelvin spring", true),
      creepdem::number_param("c_kn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Kelvin dashpot at |f| = F_ref (inf: locked)", true),
      creepdem::number_param("k_ms", "N/m", 0, kTiny, 1e15, "shear Maxwell spring", true),
      creepdem::number_param("c_ms", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Maxwell dashpot at |F| = F_ref (inf: locked)", true),
      creepdem::number_param("k_ks", "N/m", 0, kTiny, 1e15, "shear Kelvin spring", true),
      creepdem::number_param("c_ks", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Kelvin dashpot at |f| = F_ref (inf: locked)", true),
      creepdem::number_param("friction", "1", 0.7, 0.0, creepdem::kUnbounded,
                             "Coulomb friction coefficient (0.7 in Ye et al. 2020; inf: no slip)"),
      creepdem::number_param("bonded_friction", "1", 1.0, 0.0, 1.0,
                             "1: bonded contacts slip at friction*|F_n| (PFC); 0: bonds never slip"),
      creepdem::number_param("F_ref", "N", 1.0, kTiny, creepdem::kUnbounded,
                             "reference force at which the dashpots have their viscosities c"),
      creepdem::number_param("n_m", "1", 1.0, 1.0, 10.0, "Maxwell dashpot Norton exponent (1: linear)"),
      creepdem::number_param("n_k", "1", 1.0, 1.0, 10.0, "Kelvin dashpot Norton exponent (1: linear)"),
  };
  static constexpr creepdem_history_slot history[] = {
      {"shear", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_dashpot", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"u_prev", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_dashpot", "m", CREEPDEM_HISTORY_SCALAR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
  };

  static std::string check(const double* p) {
    if (p[kBondedFriction] != 0.0 && p[kBondedFriction] != 1.0) return "bonded_friction must be 0 or 1";
    return {};
  }
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKmn], ks = p[kKms]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) {
    h[kOverlap0] = in.bonded ? in.overlap : 0.0;
    h[kUPrev] = 0.0;  // a new contact starts unloaded; this step ramps u from 0
  }

  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    const pl::Body bn = normal_body(p), bs = shear_body(p);
    const StepPair* cached = bn.is_linear() ? &linear_operators(p, bn, bs, in.dt) : nullptr;

    // Normal.
    const double u0 = h[kUPrev], u1 = in.overlap - h[kOverlap0];
    pl::State<1> n{{h[kUKelvin]}, {h[kUDashpot]}};
    pl::step<1>(bn, in.dt, &u0, &u1, n, nullptr, cached ? &cached->normal : nullptr);
    double fn = creepdem::burgers::force(bn.linear, u1, n.uk[0], n.ud[0]);
    if (!in.bonded && fn < 0) {  // separated from the deformed contact: unloaded recovery this step
      n = {{h[kUKelvin]}, {h[kUDashpot]}};
      pl::recover_unloaded(bn, in.dt, n.uk[0]);
      fn = 0;
    }
    h[kUPrev] = u1, h[kUKelvin] = n.uk[0], h[kUDashpot] = n.ud[0];
    out.normal_force = fn;

    // Shear: the vector element, then Coulomb slip on the end-of-step displacement.
    double* s = h + kShear;
    pl::State<3> st;
    double s1[3];
    for (int d = 0; d < 3; ++d) {
      st.uk[d] = h[kShearKelvin + d], st.ud[d] = h[kShearDashpot + d];
      s1[d] = s[d] + in.shear_velocity[d] * in.dt;
    }
    const creepdem::burgers::StepOperator op =
        pl::step<3>(bs, in.dt, s, s1, st, nullptr, cached ? &cached->shear : nullptr);
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      s[d] = s1[d];
      f[d] = creepdem::burgers::force(bs.linear, s[d], st.uk[d], st.ud[d]);
      f2 += f[d] * f[d];
    }
    const double fmax = creepdem::burgers::coulomb_limit(p[kFriction], p[kBondedFriction], in.bonded != 0, fn);
    if (f2 > fmax * fmax) {
      const double scale = fmax / std::sqrt(f2);
      for (int d = 0; d < 3; ++d) {
        const double correction = (f[d] * scale - f[d]) / op.k_eff;
        s[d] += correction;
        st.uk[d] += op.w[0] * correction;
        st.ud[d] += op.w[1] * correction;
        f[d] = creepdem::burgers::force(bs.linear, s[d], st.uk[d], st.ud[d]);
      }
    }
    for (int d = 0; d < 3; ++d) {
      h[kShearKelvin + d] = st.uk[d], h[kShearDashpot + d] = st.ud[d];
      out.shear_force[d] = f[d];
    }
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
    return e;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(BurgersPowerlaw)
