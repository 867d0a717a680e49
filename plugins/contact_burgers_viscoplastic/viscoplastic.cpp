// Contact plugin `burgers_viscoplastic`: the `burgers` contact with a Bingham viscoplastic slider in
// series, for irrecoverable strain after unloading beyond the Maxwell dashpot's (the
// `viscoplastic_flow` cause of creepdem diagnose). With F_y = inf or c_p = inf (and the shear slider
// off) it is `burgers` operation for operation.
//
// Physics: a slider in series with the Maxwell and Kelvin bodies; it is locked while |F| <= F_y and
// flows at (|F| - F_y)/c_p along F above (viscoplastic_step.hpp). Under a constant force F > F_y the
// contact creeps at the Burger's rate plus (F - F_y)/c_p; after unloading the slider keeps its flow, so the
// residual displacement is the Burger's one (Maxwell dashpot) plus the slider's. Normal direction:
// (F_y, c_p); shear direction (tangent vectors, |F_s| the magnitude): its own (F_ys, c_ps), off by
// default. Separation, tension of bonds and Coulomb slip are the `burgers` contact's (Coulomb slip acts
// on top: it caps the shear force, the slider only adds rate-dependent flow below the cap).
//
// Parameters (SI): the ten of `burgers` (k_mn, c_mn, k_kn, c_kn, k_ms, c_ms, k_ks, c_ks, friction,
// bonded_friction), plus
//   F_y    N      normal yield force of the slider, >= 0 (inf: no slider)                  required
//   c_p    N*s/m  normal viscosity of the slider, > 0 (inf: no slider)                     required
//   F_ys   N      shear yield force, >= 0 (default inf: no shear slider)
//   c_ps   N*s/m  shear viscosity, > 0 (default inf: no shear slider)
//
// Integration: piecewise exact (locked / flowing segments, each an exact linear step; the switching time
// found to 1e-12 F_y), see viscoplastic_step.hpp. Coulomb slip moves the end-of-step displacement of the
// last segment; a flowing slider takes its share c_e/c_p of the corrected joint dashpot flow.
// stiffness(): k_mn, k_ms. stored_energy(): the two springs, normal and shear.
#include "viscoplastic_step.hpp"

#include <creepdem/plugin_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace {

namespace vp = creepdem::burgers_viscoplastic;

enum P { kKmn, kCmn, kKkn, kCkn, kKms, kCms, kKks, kCks, kFriction, kBondedFriction, kFy, kCp, kFys, kCps };
enum H {
  kShear = 0, kShearKelvin = 3, kShearDashpot = 6, kUPrev = 9, kUKelvin = 10, kUDashpot = 11, kOverlap0 = 12,
  kUPlastic = 13, kShearPlastic = 14
};

constexpr double kTiny = 1e-300;

vp::Body normal_body(const double* p) { return {{p[kKmn], p[kCmn], p[kKkn], p[kCkn]}, p[kFy], p[kCp]}; }
vp::Body shear_body(const double* p) { return {{p[kKms], p[kCms], p[kKks], p[kCks]}, p[kFys], p[kCps]}; }

// Both modes' whole-step operators of both directions for one parameter set and dt, cached per thread
// as in `burgers` (only a step that switches modes makes new ones, for its two segments).
struct Operators {
  double key[11] = {};  // dt, the eight springs and dashpots, c_p, c_ps
  vp::FullStep normal, shear;
  bool valid = false;
};

const Operators& operators(const double* p, const vp::Body& bn, const vp::Body& bs, double dt) {
  constexpr size_t kSlots = 16;
  thread_local Operators cache[kSlots];
  const size_t slot = size_t((uint64_t(reinterpret_cast<uintptr_t>(p)) >> 3) * 0x9E3779B97F4A7C15ull >> 60) % kSlots;
  Operators& c = cache[slot];
  const double key[11] = {dt, p[kKmn], p[kCmn], p[kKkn], p[kCkn], p[kKms], p[kCms], p[kKks], p[kCks], p[kCp], p[kCps]};
  if (!c.valid || !std::equal(key, key + 11, c.key)) {
    std::copy(key, key + 11, c.key);
    c.normal = vp::make_full_step(bn, dt);
    c.shear = vp::make_full_step(bs, dt);
    c.valid = true;
  }
  return c;
}

// Advances one direction: the plain `burgers` step when the slider is off, else the slider's step.
template <int N>
vp::StepResult advance(const vp::Body& b, const vp::FullStep& full, double dt, const double* u0, const double* u1,
                       vp::State<N>& s) {
  if (b.has_slider()) return vp::step<N>(b, dt, u0, u1, s, &full);
  vp::StepResult r;
  r.op = full.locked;
  for (int d = 0; d < N; ++d) creepdem::burgers::advance(b.linear, r.op, u0[d], u1[d], s.uk[d], s.ud[d]);
  return r;
}

struct BurgersViscoplastic {
  static constexpr const char* name = "burgers_viscoplastic";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Burger's contact plus a Bingham viscoplastic slider in series (yield F_y, viscosity c_p): permanent flow";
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
      creepdem::number_param("F_y", "N", 0, 0.0, creepdem::kUnbounded,
                             "normal yield force of the viscoplastic slider (inf: no slider)", true),
      creepdem::number_param("c_p", "N*s/m", 0, kTiny, creepdem::kUnbounded,
                             "normal viscosity of the viscoplastic slider (inf: no slider)", true),
      creepdem::number_param("F_ys", "N", creepdem::kUnbounded, 0.0, creepdem::kUnbounded,
                             "shear yield force of the slider (inf: no shear slider)"),
      creepdem::number_param("c_ps", "N*s/m", creepdem::kUnbounded, kTiny, creepdem::kUnbounded,
                             "shear viscosity of the slider (inf: no shear slider)"),
  };
  static constexpr creepdem_history_slot history[] = {
      {"shear", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_kelvin", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"shear_dashpot", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
      {"u_prev", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_kelvin", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_dashpot", "m", CREEPDEM_HISTORY_SCALAR},
      {"overlap0", "m", CREEPDEM_HISTORY_SCALAR},
      {"u_plastic", "m", CREEPDEM_HISTORY_SCALAR},
      {"shear_plastic", "m", CREEPDEM_HISTORY_TANGENT_VECTOR},
  };

  static std::string check(const double* p) {
    if (p[kBondedFriction] != 0.0 && p[kBondedFriction] != 1.0) return "bonded_friction must be 0 or 1";
    return {};
  }
  static void stiffness(const double* p, double& kn, double& ks) { kn = p[kKmn], ks = p[kKms]; }
  static void init_history(const double*, const creepdem_contact_input& in, double* h) {
    h[kOverlap0] = in.bonded ? in.overlap : 0.0;
    h[kUPrev] = 0.0;
  }

  static void compute(const double* p, const creepdem_contact_input& in, double* h, creepdem_contact_output& out) {
    const vp::Body bn = normal_body(p), bs = shear_body(p);
    const Operators& ops = operators(p, bn, bs, in.dt);

    // Normal.
    const double u0 = h[kUPrev], u1 = in.overlap - h[kOverlap0];
    vp::State<1> n{{h[kUKelvin]}, {h[kUDashpot]}, {h[kUPlastic]}};
    advance<1>(bn, ops.normal, in.dt, &u0, &u1, n);
    double fn = vp::force(bn, u1, n.uk[0], n.ud[0], n.up[0]);
    if (!in.bonded && fn < 0) {  // separated: unloaded recovery this step (the slider is locked at F = 0)
      n = {{h[kUKelvin]}, {h[kUDashpot]}, {h[kUPlastic]}};
      creepdem::burgers::recover_unloaded(bn.linear, in.dt, n.uk[0]);
      fn = 0;
    }
    h[kUPrev] = u1, h[kUKelvin] = n.uk[0], h[kUDashpot] = n.ud[0], h[kUPlastic] = n.up[0];
    out.normal_force = fn;

    // Shear.
    double* s = h + kShear;
    vp::State<3> st;
    double s1[3];
    for (int d = 0; d < 3; ++d) {
      st.uk[d] = h[kShearKelvin + d], st.ud[d] = h[kShearDashpot + d], st.up[d] = h[kShearPlastic + d];
      s1[d] = s[d] + in.shear_velocity[d] * in.dt;
    }
    const vp::StepResult r = advance<3>(bs, ops.shear, in.dt, s, s1, st);
    double f[3], f2 = 0;
    for (int d = 0; d < 3; ++d) {
      s[d] = s1[d];
      f[d] = vp::force(bs, s[d], st.uk[d], st.ud[d], st.up[d]);
      f2 += f[d] * f[d];
    }
    const double fmax = creepdem::burgers::coulomb_limit(p[kFriction], p[kBondedFriction], in.bonded != 0, fn);
    if (f2 > fmax * fmax) {
      const double scale = fmax / std::sqrt(f2);
      for (int d = 0; d < 3; ++d) {
        const double correction = (f[d] * scale - f[d]) / r.op.k_eff;
        const double flow = r.op.w[1] * correction;
        s[d] += correction;
        st.uk[d] += r.op.w[0] * correction;
        if (r.slider_share > 0) {
          st.up[d] += r.slider_share * flow;
          st.ud[d] += flow - r.slider_share * flow;
        } else {
          st.ud[d] += flow;
        }
        f[d] = vp::force(bs, s[d], st.uk[d], st.ud[d], st.up[d]);
      }
    }
    for (int d = 0; d < 3; ++d) {
      h[kShearKelvin + d] = st.uk[d], h[kShearDashpot + d] = st.ud[d], h[kShearPlastic + d] = st.up[d];
      out.shear_force[d] = f[d];
    }
    out.status = 0;
  }

  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    double stretch = in.overlap - h[kOverlap0] - h[kUPlastic] - h[kUKelvin] - h[kUDashpot];
    if (!in.bonded && stretch < 0) stretch = 0;
    double e = 0.5 * p[kKmn] * stretch * stretch + 0.5 * p[kKkn] * h[kUKelvin] * h[kUKelvin];
    for (int d = 0; d < 3; ++d) {
      const double ss = h[kShear + d] - h[kShearPlastic + d] - h[kShearKelvin + d] - h[kShearDashpot + d];
      e += 0.5 * p[kKms] * ss * ss + 0.5 * p[kKks] * h[kShearKelvin + d] * h[kShearKelvin + d];
    }
    return e;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(BurgersViscoplastic)
