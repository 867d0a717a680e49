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
  static void compute_lanes(const creepdem_contact_lanes& l);
  static double stored_energy(const double* p, const creepdem_contact_input& in, const double* h) {
    const double u = in.overlap - h[kOverlap0];
    const double en = (in.bonded || u > 0) ? 0.5 * p[kKn] * u * u : 0.0;
    const double s2 = h[0] * h[0] + h[1] * h[1] + h[2] * h[2];
    return en + 0.5 * p[kKs] * s2;
  }
};

// compute for a run of contacts as arrays (ABI 1.2): the same arithmetic in the same order, without branches, so
// that the compiler computes several contacts at once. Every candidate value is computed and the right one
// selected, which gives compute's bits: where compute skips an operation, the lane selects the value compute keeps.
// Tests are written as 1.0 or 0.0 and combined by arithmetic, each result chosen by one selection: GCC 12
// vectorises no selection between masks, which a chain of ?: or a bool variable becomes.

// The parameters of one contact with its tests as 1.0 or 0.0, from one set.
struct LaneParams {
  double kn, ks, mu, gn, gt;
  double limit;        // limit_damping
  double never_slips;  // bonded_friction == 0
  double springless;   // no shear spring and no shear damping: no shear force, the history untouched
  double has_spring, spring;  // ks > 0, and ks or 1 (a divisor that is never 0)
};
inline LaneParams lane_params(const double* p) {
  return {p[kKn], p[kKs], p[kMu], p[kGammaN], p[kGammaT], p[kLimitDamping] != 0.0 ? 1.0 : 0.0,
          p[kBondedFriction] == 0.0 ? 1.0 : 0.0, (p[kKs] == 0.0 ? 1.0 : 0.0) * (p[kGammaT] == 0.0 ? 1.0 : 0.0),
          p[kKs] > 0 ? 1.0 : 0.0, p[kKs] > 0 ? p[kKs] : 1.0};
}

// Where lane e's parameters come from: one set for all (a loop invariant) ...
struct OneSet {
  LaneParams p;
  const LaneParams& operator[](int) const { return p; }
};
// ... or each contact's own, copied into an array first (so that the law's loop reads them as lanes).
constexpr int kChunk = 64;
struct EachSet {
  LaneParams p[kChunk];
  const LaneParams& operator[](int e) const { return p[e]; }
};

// The law for contacts c0 + [0, m). The shear spring's new extension goes to (sx, sy, sz) when kInPlace (no contact
// is springless), else to (nx, ny, nz) for the caller to keep or drop.
template <bool kInPlace, class Sets>
inline __attribute__((always_inline)) void linear_chunk(
    const Sets& q, int c0, int m, double dt, const double* __restrict ov, const double* __restrict rate,
    const double* __restrict meff, const double* __restrict svx, const double* __restrict svy,
    const double* __restrict svz, const double* __restrict bonded, double* __restrict sx, double* __restrict sy,
    double* __restrict sz, const double* __restrict ov0, double* __restrict fn, double* __restrict fx,
    double* __restrict fy, double* __restrict fz, double* __restrict nx, double* __restrict ny,
    double* __restrict nz) {
  for (int e = 0; e < m; ++e) {
    const int c = c0 + e;
    const LaneParams& p = q[e];
    const double b = bonded[c], mass = meff[c];
    const double elastic = p.kn * (ov[c] - ov0[c]);
    const double total = elastic + p.gn * mass * rate[c];
    // An unbonded contact only pushes; with limit_damping its damped force is cut at 0 too.
    const double zeroed = ((elastic <= 0 ? 1.0 : 0.0) + (total < 0 ? p.limit : 0.0)) * (1.0 - b);
    const double f_n = zeroed != 0.0 ? 0.0 : total;
    fn[c] = f_n;
    const double vx = svx[c], vy = svy[c], vz = svz[c];
    const double s0x = sx[c] + vx * dt, s0y = sy[c] + vy * dt, s0z = sz[c] + vz * dt;
    const double f0x = p.ks * s0x + p.gt * mass * vx, f0y = p.ks * s0y + p.gt * mass * vy,
                 f0z = p.ks * s0z + p.gt * mass * vz;
    const double f2 = f0x * f0x + f0y * f0y + f0z * f0z;
    const double fmax = p.mu * std::abs(f_n);
    const double slips = f2 > fmax * fmax ? 1.0 - b * p.never_slips : 0.0;  // a bond with never_slips holds
    const double scale = f2 > 0 ? fmax / std::sqrt(f2 > 0 ? f2 : 1.0) : 0.0;
    const double gx = f0x * scale, gy = f0y * scale, gz = f0z * scale;
    // On slip the spring keeps what the capped force leaves after damping.
    const double tx = p.has_spring != 0.0 ? (gx - p.gt * mass * vx) / p.spring : 0.0;
    const double ty = p.has_spring != 0.0 ? (gy - p.gt * mass * vy) / p.spring : 0.0;
    const double tz = p.has_spring != 0.0 ? (gz - p.gt * mass * vz) / p.spring : 0.0;
    const double ux = slips != 0.0 ? tx : s0x, uy = slips != 0.0 ? ty : s0y, uz = slips != 0.0 ? tz : s0z;
    if constexpr (kInPlace)
      sx[c] = ux, sy[c] = uy, sz[c] = uz;
    else
      nx[e] = ux, ny[e] = uy, nz[e] = uz;
    fx[c] = slips != 0.0 ? gx : f0x, fy[c] = slips != 0.0 ? gy : f0y, fz[c] = slips != 0.0 ? gz : f0z;
  }
}

// All contacts of one parameter set; restrict parameters (the arrays do not overlap).
CREEPDEM_LANES_CLONES void linear_lanes_one_set(
    int n, double dt, const double* params, const double* __restrict ov, const double* __restrict rate,
    const double* __restrict meff, const double* __restrict svx, const double* __restrict svy,
    const double* __restrict svz, const double* __restrict bonded, double* __restrict sx, double* __restrict sy,
    double* __restrict sz, const double* __restrict ov0, double* __restrict fn, double* __restrict fx,
    double* __restrict fy, double* __restrict fz) {
  const OneSet q{lane_params(params)};
  if (q.p.springless == 0.0) {
    linear_chunk<true>(q, 0, n, dt, ov, rate, meff, svx, svy, svz, bonded, sx, sy, sz, ov0, fn, fx, fy, fz, nullptr,
                       nullptr, nullptr);
    return;
  }
  // No shear spring nor damping: the normal force only, the history kept as it was.
  double nx[kChunk], ny[kChunk], nz[kChunk];
  for (int c0 = 0; c0 < n; c0 += kChunk)
    linear_chunk<false>(q, c0, std::min(kChunk, n - c0), dt, ov, rate, meff, svx, svy, svz, bonded, sx, sy, sz, ov0,
                        fn, fx, fy, fz, nx, ny, nz);
  for (int c = 0; c < n; ++c) fx[c] = fy[c] = fz[c] = 0.0;
}

// Each contact with its own parameter set, in chunks: the sets copied into an array, then the law over the chunk.
CREEPDEM_LANES_CLONES void linear_lanes_each_set(
    int n, double dt, const double* __restrict table, const uint32_t* __restrict set, int pc,
    const double* __restrict ov, const double* __restrict rate, const double* __restrict meff,
    const double* __restrict svx, const double* __restrict svy, const double* __restrict svz,
    const double* __restrict bonded, double* __restrict sx, double* __restrict sy, double* __restrict sz,
    const double* __restrict ov0, double* __restrict fn, double* __restrict fx, double* __restrict fy,
    double* __restrict fz) {
  EachSet q;
  double nx[kChunk], ny[kChunk], nz[kChunk];
  for (int c0 = 0; c0 < n; c0 += kChunk) {
    const int m = std::min(kChunk, n - c0);
    for (int e = 0; e < m; ++e) q.p[e] = lane_params(table + size_t(set[c0 + e]) * size_t(pc));
    linear_chunk<false>(q, c0, m, dt, ov, rate, meff, svx, svy, svz, bonded, sx, sy, sz, ov0, fn, fx, fy, fz, nx,
                        ny, nz);
    for (int e = 0; e < m; ++e) {
      const int c = c0 + e;
      if (q.p[e].springless != 0.0)
        fx[c] = fy[c] = fz[c] = 0.0;
      else
        sx[c] = nx[e], sy[c] = ny[e], sz[c] = nz[e];
    }
  }
}

void Linear::compute_lanes(const creepdem_contact_lanes& l) {
  const int hs = l.history_stride;
  double *sx = l.history + kShear * hs, *ov0 = l.history + kOverlap0 * hs;
  if (l.shared_params)
    linear_lanes_one_set(l.count, l.dt, l.shared_params, l.overlap, l.overlap_rate, l.mass_eff, l.shear_velocity_x,
                         l.shear_velocity_y, l.shear_velocity_z, l.bonded, sx, sx + hs, sx + 2 * hs, ov0,
                         l.normal_force, l.shear_force_x, l.shear_force_y, l.shear_force_z);
  else
    linear_lanes_each_set(l.count, l.dt, l.param_table, l.param_index, l.param_count, l.overlap, l.overlap_rate,
                          l.mass_eff, l.shear_velocity_x, l.shear_velocity_y, l.shear_velocity_z, l.bonded, sx,
                          sx + hs, sx + 2 * hs, ov0, l.normal_force, l.shear_force_x, l.shear_force_y,
                          l.shear_force_z);
}

}  // namespace

CREEPDEM_CONTACT_PLUGIN(Linear)
