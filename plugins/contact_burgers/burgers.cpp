// Contact plugin `burgers`: Burger's viscoelastic contact (PFC's Burger's model) for the asphalt mortar
// (mortar-mortar, Eq. 1 of Ye et al. 2020, and aggregate-mortar, Eq. 2). A Maxwell body in series with a
// Kelvin body in the normal direction and, per component, in the shear direction.
//
// Each direction is displacement-driven and integrated exactly over the step for a displacement that
// varies linearly within it (burgers_element.hpp), so the creep response does not depend on dt even at
// steps that are a sizeable fraction of the retardation time c_k/k_k.
//
// Normal: u = overlap - overlap0 (overlap0 = the overlap when a bonded contact is created, else 0), with
// u at the start of the step kept in the history. F_n = k_mn (u - u_k - u_d).
//   Bonded contacts carry tension. An unbonded contact never pulls: when the step would end with F_n < 0
//   the spheres have separated from the creep-deformed contact, so for that step F_n = 0, the Maxwell
//   dashpot keeps the flow it has (no force, no flow) and the Kelvin body recovers freely,
//   u_k *= exp(-k_kn dt / c_kn). Contact resumes when u again exceeds u_k + u_d (the engine forgets the
//   whole history once the geometric overlap is <= 0, as for every unbonded contact).
// Shear: the same element per component of the tangent vectors (total shear displacement s, Kelvin s_k,
// dashpot s_d; the engine rotates them into the current tangent plane), driven by s += shear_velocity dt.
//   Coulomb slip: if |F_s| > F_max the end-of-step shear displacement is moved back, along F_s, by exactly
//   the amount that makes the end-of-step force equal F_max F_s/|F_s| (the force is affine in it, slope
//   k_eff); the Kelvin and dashpot states follow the corrected displacement ramp, so the elements have seen
//   the capped force and the excess became slip.
//   F_max = friction * F_n for an unbonded contact (0 while it is separated, so its shear force is 0 too).
//   For a bonded contact, bonded_friction = 1 (default) applies F_max = friction * |F_n|, as PFC's Burger's
//   model applies friction regardless of bonding (the paper's mortar contacts: friction 0.7); a bond in
//   tension then slips at friction * |tension|. bonded_friction = 0 lets a bond carry any shear (no slip).
// stiffness(): k_mn, k_ms (the instantaneous response, which sets the critical step).
// stored_energy(): elastic energy of the Maxwell and Kelvin springs, normal and shear.
#include "burgers_element.hpp"

#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

using creepdem::burgers::Element;

enum P { kKmn, kCmn, kKkn, kCkn, kKms, kCms, kKks, kCks, kFriction, kBondedFriction };
enum H { kShear = 0, kShearKelvin = 3, kShearDashpot = 6, kUPrev = 9, kUKelvin = 10, kUDashpot = 11, kOverlap0 = 12 };

constexpr double kTiny = 1e-300;  // every spring and dashpot must be > 0

Element normal_element(const double* p) { return {p[kKmn], p[kCmn], p[kKkn], p[kCkn]}; }
Element shear_element(const double* p) { return {p[kKms], p[kCms], p[kKks], p[kCks]}; }

// The step operators of one parameter set and dt. Two make_step calls cost about 70 ns, more than the
// rest of the law, and every contact of a parameter set shares them, so each thread keeps the last few,
// keyed by the values themselves (never stale, whatever happens to the parameter table). With one
// parameter set per contact (Weibull heterogeneity) the cache misses and the law costs ~100 ns a call.
struct StepPair {
  double key[9] = {};  // dt and the eight springs and dashpots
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

struct Burgers {
  static constexpr const char* name = "burgers";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Burger's viscoelastic contact (Maxwell + Kelvin in series, normal and shear), exact step, Coulomb slip";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_mn", "N/m", 0, kTiny, 1e15, "normal Maxwell spring", true),
      creepdem::number_param("c_mn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Maxwell dashpot (inf: locked)", true),
      creepdem::number_param("k_kn", "N/m", 0, kTiny, 1e15, "normal Kelvin spring", true),
      creepdem::number_param("c_kn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Kelvin dashpot (inf: locked)", true),
      creepdem::number_param("k_ms", "N/m", 0, kTiny, 1e15, "shear Maxwell spring", true),
      creepdem::number_param("c_ms", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Maxwell dashpot (inf: locked)", true),
      creepdem::number_param("k_ks", "N/m", 0, kTiny, 1e15, "shear Kelvin spring", true),
      creepdem::number_param("c_ks", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Kelvin dashpot (inf: locked)", true),
      creepdem::number_param("friction", "1", 0.7, 0.0, creepdem::kUnbounded,
                             "Coulomb friction coefficient (0.7 in Ye et al. 2020; inf: no slip)"),
      creepdem::number_param("bonded_friction", "1", 1.0, 0.0, 1.0,
                             "1: bonded contacts slip at friction*|F_n| (PFC); 0: bonds never slip"),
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
    using namespace creepdem::burgers;
    const Element en = normal_element(p), es = shear_element(p);
    const StepPair& ops = step_operators(p, in.dt);

    // Normal.
    const StepOperator& sn = ops.normal;
    const double u1 = in.overlap - h[kOverlap0];
    double uk = h[kUKelvin], ud = h[kUDashpot];
    advance(en, sn, h[kUPrev], u1, uk, ud);
    double fn = force(en, u1, uk, ud);
    if (!in.bonded && fn < 0) {  // separated from the deformed contact: unloaded recovery this step
      uk = h[kUKelvin], ud = h[kUDashpot];
      recover_unloaded(en, in.dt, uk);
      fn = 0;
    }
    h[kUPrev] = u1, h[kUKelvin] = uk, h[kUDashpot] = ud;
    out.normal_force = fn;

    // Shear.
    const StepOperator& ss = ops.shear;
    double* s = h + kShear;
    double* sk = h + kShearKelvin;
    double* sd = h + kShearDashpot;
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      const double s0 = s[d], s1 = s0 + in.shear_velocity[d] * in.dt;
      advance(es, ss, s0, s1, sk[d], sd[d]);
      s[d] = s1;
      f[d] = force(es, s1, sk[d], sd[d]);
      f2 += f[d] * f[d];
    }
    const double fmax = creepdem::burgers::coulomb_limit(p[kFriction], p[kBondedFriction], in.bonded != 0, fn);
    if (f2 > fmax * fmax) {
      const double scale = fmax / std::sqrt(f2);
      for (int d = 0; d < 3; ++d) {
        // Move the end-of-step displacement so the end-of-step force is the capped one (slip).
        const double correction = (f[d] * scale - f[d]) / ss.k_eff;
        s[d] += correction;
        sk[d] += ss.w[0] * correction;
        sd[d] += ss.w[1] * correction;
        f[d] = force(es, s[d], sk[d], sd[d]);
      }
    }
    for (int d = 0; d < 3; ++d) out.shear_force[d] = f[d];
    out.status = 0;
  }

  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    double stretch = in.overlap - h[kOverlap0] - h[kUKelvin] - h[kUDashpot];
    if (!in.bonded && stretch < 0) stretch = 0;  // slack: an unbonded contact stores nothing in tension
    double e = 0.5 * p[kKmn] * stretch * stretch + 0.5 * p[kKkn] * h[kUKelvin] * h[kUKelvin];
    for (int d = 0; d < 3; ++d) {
      const double ss = h[kShear + d] - h[kShearKelvin + d] - h[kShearDashpot + d];
      e += 0.5 * p[kKms] * ss * ss + 0.5 * p[kKks] * h[kShearKelvin + d] * h[kShearKelvin + d];
    }
    return e;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(Burgers)
