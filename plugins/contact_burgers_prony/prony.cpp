// Contact plugin `burgers_prony`: the generalised Burger's contact, a Maxwell body in series with up to
// four Kelvin bodies per direction (a discrete retardation spectrum), for primary creep that one Kelvin
// element cannot carry (the `retardation_spectrum` cause of creepdem diagnose). With only the first
// Kelvin body given it is `burgers` operation for operation.
//
// Physics: per direction J(t) = 1/k_m + t/c_m + sum_i (1 - exp(-t k_i/c_i))/k_i (prony_element.hpp).
// Normal, shear (per component of the tangent vectors), separation of unbonded contacts (F_n = 0 and free
// recovery of every Kelvin body), tension of bonds and Coulomb slip are exactly those of `burgers`.
//
// Parameters (SI): the ten of `burgers` (k_mn, c_mn, k_kn, c_kn, k_ms, c_ms, k_ks, c_ks, friction,
// bonded_friction; k_kn, c_kn and k_ks, c_ks are Kelvin body 1), plus for i = 2, 3, 4
//   k_kn<i>  N/m    normal Kelvin spring i, > 0 when c_kn<i> is finite (default 0)
//   c_kn<i>  N*s/m  normal Kelvin dashpot i (default inf: body i absent)
//   k_ks<i>  N/m    shear Kelvin spring i (default 0)
//   c_ks<i>  N*s/m  shear Kelvin dashpot i (default inf: absent)
//
// Integration: exact for a displacement linear in time over the step, at any step (matrix functions of
// the up-to-5x5 state matrix through its symmetric similarity transform and Jacobi eigenpairs, see
// prony_element.hpp; < 1e-9 relative against RK4). The step operators are cached per thread and
// parameter set, as in `burgers`.
// stiffness(): k_mn, k_ms. stored_energy(): the Maxwell and every Kelvin spring, normal and shear.
#include "prony_element.hpp"

#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

namespace pr = creepdem::prony;
namespace bg = creepdem::burgers;

enum P {
  kKmn, kCmn, kKkn, kCkn, kKms, kCms, kKks, kCks, kFriction, kBondedFriction,
  kExtraNormal = 10,  // k_kn2, c_kn2, k_kn3, c_kn3, k_kn4, c_kn4
  kExtraShear = 16,   // k_ks2, c_ks2, ...
  kParamCount = 22
};
enum H {
  kShear = 0, kShearKelvin = 3, kShearDashpot = 6, kUPrev = 9, kUKelvin = 10, kUDashpot = 11, kOverlap0 = 12,
  kUKelvinExtra = 13,      // u_kelvin2..4
  kShearKelvinExtra = 16,  // shear_kelvin2..4, three doubles each
};

constexpr double kTiny = 1e-300;
constexpr int kExtra = pr::kMaxKelvin - 1;

bool has_extra(const double* p) {
  for (int i = 0; i < kExtra; ++i)
    if (std::isfinite(p[kExtraNormal + 2 * i + 1]) || std::isfinite(p[kExtraShear + 2 * i + 1])) return true;
  return false;
}

pr::Body body(const double* p, int km, int extra) {
  pr::Body b;
  b.k_m = p[km], b.c_m = p[km + 1], b.kelvin = pr::kMaxKelvin;
  b.k[0] = p[km + 2], b.c[0] = p[km + 3];
  for (int i = 0; i < kExtra; ++i) b.k[i + 1] = p[extra + 2 * i], b.c[i + 1] = p[extra + 2 * i + 1];
  return b;
}
pr::Body normal_body(const double* p) { return body(p, kKmn, kExtraNormal); }
pr::Body shear_body(const double* p) { return body(p, kKms, kExtraShear); }
bg::Element normal_element(const double* p) { return {p[kKmn], p[kCmn], p[kKkn], p[kCkn]}; }
bg::Element shear_element(const double* p) { return {p[kKms], p[kCms], p[kKks], p[kCks]}; }

// Both directions' step operators for one parameter set and dt: the two-element ones when the extra
// Kelvin bodies are all absent (then the law is `burgers`), else the general ones. Cached per thread,
// keyed by the values themselves, as in `burgers`.
struct Operators {
  double key[21] = {};  // dt, the 8 springs and dashpots of `burgers`, the 12 extra ones
  bool general = false;
  bg::StepOperator normal2, shear2;
  pr::StepOperator normal, shear;
  bool valid = false;
};

const Operators& operators(const double* p, double dt) {
  constexpr size_t kSlots = 16;
  thread_local Operators cache[kSlots];
  const size_t slot = size_t((uint64_t(reinterpret_cast<uintptr_t>(p)) >> 3) * 0x9E3779B97F4A7C15ull >> 60) % kSlots;
  Operators& c = cache[slot];
  double key[21] = {dt, p[kKmn], p[kCmn], p[kKkn], p[kCkn], p[kKms], p[kCms], p[kKks], p[kCks]};
  std::copy(p + kExtraNormal, p + kParamCount, key + 9);
  if (!c.valid || !std::equal(key, key + 21, c.key)) {
    std::copy(key, key + 21, c.key);
    c.general = has_extra(p);
    if (c.general) {
      c.normal = pr::make_step(normal_body(p), dt);
      c.shear = pr::make_step(shear_body(p), dt);
    } else {
      c.normal2 = bg::make_step(normal_element(p), dt);
      c.shear2 = bg::make_step(shear_element(p), dt);
    }
    c.valid = true;
  }
  return c;
}

// One direction's stepping, either the `burgers` element (state x[0] = Kelvin 1, x[4] = dashpot) or the
// general body; the same calls, so compute() is written once.
struct Direction {
  bool general;
  const pr::Body& body;
  const bg::Element& element;
  const pr::StepOperator& op;
  const bg::StepOperator& op2;

  void advance(double u0, double u1, pr::State& s) const {
    if (general) pr::advance(body, op, u0, u1, s);
    else bg::advance(element, op2, u0, u1, s.x[0], s.x[pr::kMaxKelvin]);
  }
  double force(double u, const pr::State& s) const {
    return general ? pr::force(body, u, s) : bg::force(element, u, s.x[0], s.x[pr::kMaxKelvin]);
  }
  double k_eff() const { return general ? op.k_eff : op2.k_eff; }
  void shift_end(double du, pr::State& s) const {
    if (general) return pr::shift_end(op, du, s);
    s.x[0] += op2.w[0] * du;
    s.x[pr::kMaxKelvin] += op2.w[1] * du;
  }
  void recover_unloaded(double h, pr::State& s) const {
    if (general) return pr::recover_unloaded(body, h, s);
    bg::recover_unloaded(element, h, s.x[0]);
  }
};

// The state of one direction (component d of the shear vectors, or the normal scalars) to and from the history.
pr::State load_normal(const double* h) {
  pr::State s;
  s.x[0] = h[kUKelvin], s.x[pr::kMaxKelvin] = h[kUDashpot];
  for (int i = 0; i < kExtra; ++i) s.x[i + 1] = h[kUKelvinExtra + i];
  return s;
}
void store_normal(const pr::State& s, double* h) {
  h[kUKelvin] = s.x[0], h[kUDashpot] = s.x[pr::kMaxKelvin];
  for (int i = 0; i < kExtra; ++i) h[kUKelvinExtra + i] = s.x[i + 1];
}
pr::State load_shear(const double* h, int d) {
  pr::State s;
  s.x[0] = h[kShearKelvin + d], s.x[pr::kMaxKelvin] = h[kShearDashpot + d];
  for (int i = 0; i < kExtra; ++i) s.x[i + 1] = h[kShearKelvinExtra + 3 * i + d];
  return s;
}
void store_shear(const pr::State& s, int d, double* h) {
  h[kShearKelvin + d] = s.x[0], h[kShearDashpot + d] = s.x[pr::kMaxKelvin];
  for (int i = 0; i < kExtra; ++i) h[kShearKelvinExtra + 3 * i + d] = s.x[i + 1];
}

#define EXTRA_KELVIN(dir, i, what)                                                                            \
  creepdem::number_param("k_k" dir #i, "N/m", 0.0, 0.0, 1e15, what " Kelvin spring " #i " (> 0 when used)"), \
      creepdem::number_param("c_k" dir #i, "N*s/m", creepdem::kUnbounded, kTiny, creepdem::kUnbounded,       \
                             what " Kelvin dashpot " #i " (inf: absent)")

struct BurgersProny {
  static constexpr const char* name = "burgers_prony";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Generalised Burger's contact: Maxwell body plus up to four Kelvin bodies per direction, exact step";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("k_mn", "N/m", 0, kTiny, 1e15, "normal Maxwell spring", true),
      creepdem::number_param("c_mn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Maxwell dashpot (inf: locked)", true),
      creepdem::number_param("k_kn", "N/m", 0, kTiny, 1e15, "normal Kelvin spring 1", true),
      creepdem::number_param("c_kn", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal Kelvin dashpot 1 (inf: locked)", true),
      creepdem::number_param("k_ms", "N/m", 0, kTiny, 1e15, "shear Maxwell spring", true),
      creepdem::number_param("c_ms", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Maxwell dashpot (inf: locked)", true),
      creepdem::number_param("k_ks", "N/m", 0, kTiny, 1e15, "shear Kelvin spring 1", true),
      creepdem::number_param("c_ks", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "shear Kelvin dashpot 1 (inf: locked)", true),
      creepdem::number_param("friction", "1", 0.7, 0.0, creepdem::kUnbounded,
                             "Coulomb friction coefficient (0.7 in Ye et al. 2020; inf: no slip)"),
      creepdem::number_param("bonded_friction", "1", 1.0, 0.0, 1.0,
                             "1: bonded contacts slip at friction*|F_n| (PFC); 0: bonds never slip"),
      EXTRA_KELVIN("n", 2, "normal"), EXTRA_KELVIN("n", 3, "normal"), EXTRA_KELVIN("n", 4, "normal"),
      EXTRA_KELVIN("s", 2, "shear"), EXTRA_KELVIN("s", 3, "shear"), EXTRA_KELVIN("s", 4, "shear"),
  };
  static_assert(sizeof(params) / sizeof(params[0]) == kParamCount);
  static constexpr creepdem_history_slot history[] = {
      {"shear", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_dashpot", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"u_prev", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_dashpot", "m", CREEPDEM_HISTORY_SCALAR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin2", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin3", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin4", "m", CREEPDEM_HISTORY_SCALAR},
      {"shear_kelvin2", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin3", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin4", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
  };

  static std::string check(const double* p) {
    if (p[kBondedFriction] != 0.0 && p[kBondedFriction] != 1.0) return "bonded_friction must be 0 or 1";
    for (int dir = 0; dir < 2; ++dir)
      for (int i = 0; i < kExtra; ++i) {
        const int at = (dir == 0 ? kExtraNormal : kExtraShear) + 2 * i;
        if (std::isfinite(p[at + 1]) && !(p[at] > 0))
          return std::string("Kelvin body ") + char('2' + i) + (dir == 0 ? " (normal)" : " (shear)") +
                 " has a finite dashpot but no spring: give k_k" + (dir == 0 ? "n" : "s") + char('2' + i) + " > 0";
      }
    return {};
  }
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKmn], ks = p[kKms]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) {
    h[kOverlap0] = in.bonded ? in.overlap : 0.0;
    h[kUPrev] = 0.0;
  }

  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    const Operators& ops = operators(p, in.dt);
    const pr::Body bn = normal_body(p), bs = shear_body(p);
    const bg::Element en = normal_element(p), es = shear_element(p);
    const Direction normal{ops.general, bn, en, ops.normal, ops.normal2};
    const Direction shear{ops.general, bs, es, ops.shear, ops.shear2};

    // Normal.
    const double u1 = in.overlap - h[kOverlap0];
    pr::State n = load_normal(h);
    normal.advance(h[kUPrev], u1, n);
    double fn = normal.force(u1, n);
    if (!in.bonded && fn < 0) {  // separated: unloaded recovery this step
      n = load_normal(h);
      normal.recover_unloaded(in.dt, n);
      fn = 0;
    }
    h[kUPrev] = u1;
    store_normal(n, h);
    out.normal_force = fn;

    // Shear.
    double* s = h + kShear;
    pr::State st[3];
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      st[d] = load_shear(h, d);
      const double s0 = s[d], s1 = s0 + in.shear_velocity[d] * in.dt;
      shear.advance(s0, s1, st[d]);
      s[d] = s1;
      f[d] = shear.force(s1, st[d]);
      f2 += f[d] * f[d];
    }
    const double fmax = creepdem::burgers::coulomb_limit(p[kFriction], p[kBondedFriction], in.bonded != 0, fn);
    if (f2 > fmax * fmax) {
      const double scale = fmax / std::sqrt(f2);
      for (int d = 0; d < 3; ++d) {
        const double correction = (f[d] * scale - f[d]) / shear.k_eff();
        s[d] += correction;
        shear.shift_end(correction, st[d]);
        f[d] = shear.force(s[d], st[d]);
      }
    }
    for (int d = 0; d < 3; ++d) {
      store_shear(st[d], d, h);
      out.shear_force[d] = f[d];
    }
    out.status = 0;
  }

  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    const pr::Body bn = normal_body(p), bs = shear_body(p);
    auto springs = [](const pr::Body& b, double u, const pr::State& st, bool slack_ok) {
      double stretch = u;
      for (double x : st.x) stretch -= x;
      if (!slack_ok && stretch < 0) stretch = 0;
      double e = 0.5 * b.k_m * stretch * stretch;
      for (int i = 0; i < b.kelvin; ++i) e += 0.5 * b.k[i] * st.x[i] * st.x[i];
      return e;
    };
    double e = springs(bn, in.overlap - h[kOverlap0], load_normal(h), in.bonded != 0);
    for (int d = 0; d < 3; ++d) e += springs(bs, h[kShear + d], load_shear(h, d), true);
    return e;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(BurgersProny)
