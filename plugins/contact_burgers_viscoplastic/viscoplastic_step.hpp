// One direction of a Burger's body with a Bingham viscoplastic slider in series: the pure math of the
// `burgers_viscoplastic` contact. N = 1 component (normal) or 3 (shear, on tangent vectors).
//
// The slider (yield force F_y, viscosity c_p) carries the contact force F = k_m (u - u_p - u_k - u_d) and
//   du_p/dt = 0                                  for |F| <= F_y   (locked: the body is the Burger's one),
//   du_p/dt = (|F| - F_y)/c_p * F/|F|            for |F| >  F_y   (flowing),
// so its displacement u_p stays after unloading: the irrecoverable strain a Burger's body lacks (beyond
// its Maxwell dashpot's). In shear |F| is the magnitude of the vector (isotropic in the tangent plane).
//
// Step, with u linear in time from u0 to u1 over h, piecewise exact:
//   Locked: the `burgers` step on u - u_p.
//   Flowing in a fixed direction e: the Maxwell dashpot and the slider then move together at
//     d(u_d + u_p)/dt = F/c_m + (F - F_y e)/c_p = F/c_e - F_y e/c_p,   1/c_e = 1/c_m + 1/c_p,
//   i.e. a Burger's body with Maxwell dashpot c_e plus a constant rate, stepped exactly by
//   x1 = x0 + H (A x0 + b u0 + r) + w (u1 - u0) (burgers_element.hpp, r = (0, -F_y e/c_p)); the joint flow
//   is split afterwards with the force impulse I = integral F dt = c_e (delta(u_d + u_p) + F_y e h/c_p):
//   delta u_d = I/c_m, delta u_p = (I - F_y e h)/c_p.
//   The mode comes from the force at the start of the step; when the end of the step contradicts it,
//   the crossing time (|F| = F_y) is found by the Illinois method on the exact trajectory (to 1e-12 F_y)
//   and the rest of the step is taken in the other mode. So the step is exact up to round-off for a
//   normal force and for a shear force of fixed direction, with one assumption: the force crosses the
//   yield force at most once within a step (a second crossing needs a load reversal inside one step).
//   In shear the flow direction e is frozen at its value at the start of flowing (first order in the
//   rotation of the shear force within a step).
// F_y = 0: the slider is a linear dashpot c_p, always flowing (no switching).
#pragma once

#include "../contact_burgers/burgers_element.hpp"

#include <cmath>

namespace creepdem::burgers_viscoplastic {

using burgers::Element;
using burgers::StepOperator;

struct Body {
  Element linear;        // the Burger's springs and dashpots
  double f_y = HUGE_VAL; // yield force of the slider, N (inf: never flows)
  double c_p = HUGE_VAL; // viscosity of the slider, N s/m (inf: never flows)
  bool has_slider() const { return std::isfinite(f_y) && std::isfinite(c_p); }
};

template <int N> struct State {
  double uk[N], ud[N], up[N];  // Kelvin, Maxwell dashpot and slider displacements, m
};

enum class Mode { locked, flowing };

// What a step leaves for Coulomb slip: the last segment's operator, and the share of a change of its
// joint dashpot flow that the slider takes (0 when locked, c_e/c_p when flowing).
struct StepResult {
  StepOperator op;
  double slider_share = 0;
  int segments = 1;
};

template <int N> double norm(const double* v) {
  double s = 0;
  for (int d = 0; d < N; ++d) s += v[d] * v[d];
  return std::sqrt(s);
}

inline double force(const Body& b, double u, double uk, double ud, double up) {
  return burgers::force(b.linear, u - up, uk, ud);
}

template <int N> void forces(const Body& b, const double* u, const State<N>& s, double* f) {
  for (int d = 0; d < N; ++d) f[d] = force(b, u[d], s.uk[d], s.ud[d], s.up[d]);
}

// The step operators of the two modes over a whole step (callers may cache them: they depend on the
// parameters and the step alone).
struct FullStep {
  StepOperator locked, flowing;
};

inline Element joint_element(const Body& b) {
  return {b.linear.k_m, 1.0 / (1.0 / b.linear.c_m + 1.0 / b.c_p), b.linear.k_k, b.linear.c_k};
}

// The flowing operator depends on c_p but not on F_y (so a cache keyed on c_p is never stale); it is
// only needed, and only made, when c_p is finite.
inline FullStep make_full_step(const Body& b, double h) {
  return {burgers::make_step(b.linear, h),
          std::isfinite(b.c_p) ? burgers::make_step(joint_element(b), h) : StepOperator{}};
}

// One exact segment of length h in a fixed mode (flow direction e when flowing); `given` is the mode's
// step operator over h when the caller has it.
template <int N>
StepResult segment(const Body& b, Mode mode, const double* e, double h, const double* ua, const double* ub,
                   State<N>& s, const StepOperator* given = nullptr) {
  StepResult r;
  const Element& el = b.linear;
  if (mode == Mode::locked) {
    r.op = given ? *given : burgers::make_step(el, h);
    for (int d = 0; d < N; ++d) burgers::advance(el, r.op, ua[d] - s.up[d], ub[d] - s.up[d], s.uk[d], s.ud[d]);
    return r;
  }
  const Element joint = joint_element(b);
  const double c_e = joint.c_m;
  r.op = given ? *given : burgers::make_step(joint, h);
  r.slider_share = c_e / b.c_p;
  const StepOperator& op = r.op;
  for (int d = 0; d < N; ++d) {
    const double yield = b.f_y * e[d];
    const double f0 = force(b, ua[d], s.uk[d], s.ud[d], s.up[d]);
    const double rate_k = (f0 - el.k_k * s.uk[d]) / el.c_k;
    const double rate_flow = f0 / el.c_m + (f0 - yield) / b.c_p;  // A x0 + b u0 + r, joint dashpot row
    const double du = ub[d] - ua[d];
    const double dk = op.H[0][0] * rate_k + op.H[0][1] * rate_flow + op.w[0] * du;
    const double dflow = op.H[1][0] * rate_k + op.H[1][1] * rate_flow + op.w[1] * du;
    // Split the joint flow; the smaller share is computed directly, the larger as the remainder.
    const double impulse = c_e * (dflow + yield * h / b.c_p);
    s.uk[d] += dk;
    if (b.c_p >= el.c_m) {
      const double dp = (impulse - yield * h) / b.c_p;
      s.up[d] += dp, s.ud[d] += dflow - dp;
    } else {
      const double dd = impulse / el.c_m;
      s.ud[d] += dd, s.up[d] += dflow - dd;
    }
  }
  return r;
}

// How far the force is from the yield force, signed so that the mode holds while it is <= 0.
template <int N> double violation(const Body& b, Mode mode, const double* e, const double* f) {
  if (mode == Mode::locked) return norm<N>(f) - b.f_y;
  double along = 0;
  for (int d = 0; d < N; ++d) along += e[d] * f[d];
  return b.f_y - along;
}

// Advances s over h with u going linearly from u0 to u1 (see the header comment); `full`, when given, is
// make_full_step(b, h).
template <int N>
StepResult step(const Body& b, double h, const double* u0, const double* u1, State<N>& s,
                const FullStep* full = nullptr) {
  double f[N], e[N] = {};
  forces(b, u0, s, f);
  const double f0 = norm<N>(f);
  if (b.f_y == 0.0)  // a plain dashpot, always flowing: e is irrelevant
    return segment(b, Mode::flowing, e, h, u0, u1, s, full ? &full->flowing : nullptr);
  Mode mode = f0 > b.f_y ? Mode::flowing : Mode::locked;
  if (mode == Mode::flowing)
    for (int d = 0; d < N; ++d) e[d] = f[d] / f0;
  const double g0 = violation<N>(b, mode, e, f);  // <= 0: the start is consistent with the mode

  State<N> trial = s;
  StepResult r =
      segment(b, mode, e, h, u0, u1, trial, full ? (mode == Mode::locked ? &full->locked : &full->flowing) : nullptr);
  forces(b, u1, trial, f);
  const double g1 = violation<N>(b, mode, e, f);
  if (g1 <= 0) {
    s = trial;
    return r;
  }
  // The mode ends within the step: the crossing fraction theta by the Illinois method on g(theta).
  auto g_at = [&](double theta, State<N>& x, double* um) {
    x = s;
    for (int d = 0; d < N; ++d) um[d] = u0[d] + (u1[d] - u0[d]) * theta;
    segment(b, mode, e, theta * h, u0, um, x);
    double fx[N];
    forces(b, um, x, fx);
    return violation<N>(b, mode, e, fx);
  };
  double a = 0, ga = g0, c = 1, gb = g1, theta = 0;
  int side = 0;
  State<N> x = s;
  double um[N];
  for (int it = 0; it < 100; ++it) {
    theta = (a * gb - c * ga) / (gb - ga);
    const double gt = g_at(theta, x, um);
    if (std::abs(gt) <= 1e-12 * b.f_y || c - a <= 1e-15) break;
    if ((gt > 0) == (gb > 0)) {
      c = theta, gb = gt;
      if (side == -1) ga *= 0.5;
      side = -1;
    } else {
      a = theta, ga = gt;
      if (side == 1) gb *= 0.5;
      side = 1;
    }
  }
  s = x;  // the state at the crossing
  if (mode == Mode::locked) {
    forces(b, um, s, f);
    const double fc = norm<N>(f);
    for (int d = 0; d < N; ++d) e[d] = fc > 0 ? f[d] / fc : 0.0;
    mode = Mode::flowing;
  } else {
    mode = Mode::locked;
  }
  r = segment(b, mode, e, (1.0 - theta) * h, um, u1, s);
  r.segments = 2;
  return r;
}

}  // namespace creepdem::burgers_viscoplastic
