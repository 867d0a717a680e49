// One direction of a Burger's body whose two dashpots follow Norton's power law: the pure math of the
// `burgers_powerlaw` contact. N = 1 component (normal) or 3 (shear, on tangent vectors).
//
// A Norton dashpot of reference viscosity c carrying the force f (a vector in shear) flows at
//   du/dt = f (|f| / F_ref)^(n-1) / c,
// i.e. it is a linear dashpot of secant viscosity c_sec(|f|) = c / (|f|/F_ref)^(n-1): c is the viscosity
// at |f| = F_ref, and n = 1 is the linear dashpot. Using the magnitude of the vector keeps the shear law
// isotropic (a per-component power law would depend on the frame). The Maxwell dashpot carries the
// contact force F = k_m (u - u_k - u_d); the Kelvin dashpot carries F - k_k u_k (its spring takes the
// rest), so the Kelvin body still recovers after unloading (its dashpot force is -k_k u_k, not 0).
//
// Step, with u linear in time from u0 to u1 over h:
//   On a substep with both secant viscosities frozen the body is a linear Burger's body, stepped exactly
//   (burgers_element.hpp). The frozen value is the trapezoidal mean of the secant fluidities 1/c_sec at the
//   two ends of the substep; the end depends on it, so it is found by Picard iteration (a contraction:
//   the factor is about (n-1) times the relative force change of the substep, <= 0.02 here).
//   A predictor over the whole step at the start viscosities gives the relative change delta of each
//   dashpot force (relative to the larger end, floored at 1e-3 F_ref); the step is cut into
//   m = ceil((n-1) delta / 0.02) substeps (1 <= m <= 100).
// Accuracy: exact for n = 1 (then it is the `burgers` step, operation for operation) and whenever the
//   dashpot forces are constant over a substep (constant-force creep of the Maxwell dashpot). Otherwise
//   the only error is the fluidity's variation inside a substep: for a force changing by a fraction
//   delta_s over the substep the flow is off by O((n-1) delta_s^2) of itself (e.g. n = 2, f linear in
//   time: exact h (f0^2 + f0 f1 + f1^2)/3, scheme h (f0 + f1)^2/4, difference h (f1 - f0)^2/12), i.e.
//   ~3e-5 (n-1)^2 per substep at delta_s (n-1) = 0.02, second order in the substep. Measured against
//   RK4 (test_contact_extensions, n_m = 3, n_k = 2, the forces changing by ~100% within the step): the
//   state increment of one step is within 3e-5 of itself for steps from 1e-7 s to 5 retardation times.
//   When (n-1) delta <= 2e-9 (typical DEM steps) the predictor is the step: its flow is then off by at
//   most 1e-9 of itself (the fluidity varies by at most that much over the step).
// Cost: 1 exact linear step (make_step) per direction at DEM steps; otherwise 2 (predictor and one
//   Picard pass) when the forces barely change, up to ~5 per substep when they change a lot.
#pragma once

#include "../contact_burgers/burgers_element.hpp"

#include <algorithm>
#include <cmath>

namespace creepdem::burgers_powerlaw {

using burgers::Element;
using burgers::StepOperator;

struct Body {
  Element linear;       // springs (N/m), and the dashpots' viscosities at |f| = F_ref (N s/m)
  double f_ref = 1.0;   // N
  double n_m = 1.0;     // Maxwell dashpot exponent (1: linear)
  double n_k = 1.0;     // Kelvin dashpot exponent (1: linear)
  bool is_linear() const { return n_m == 1.0 && n_k == 1.0; }
};

constexpr double kSubstepChange = 0.02;  // largest (n - 1) * relative dashpot force change of a substep
constexpr int kMaxSubsteps = 100;
constexpr double kForceFloor = 1e-3;  // times F_ref: forces below it do not size the substeps
constexpr int kMaxPicard = 8;
constexpr double kPicardTolerance = 1e-10;  // relative change of the frozen fluidity that ends the iteration
// Below this (n - 1) * relative force change the predictor (start viscosities) is the step: the fluidity
// then varies by at most 2e-9 over the step, so the flow of the step is off by at most 1e-9 of itself.
constexpr double kNoCorrection = 2e-9;

template <int N> struct State {
  double uk[N], ud[N];  // Kelvin and Maxwell-dashpot displacements, m
};

// The two frozen viscosities of a substep, N s/m (inf: locked).
struct Viscosities {
  double c_m, c_k;
};

// Secant viscosity of a Norton dashpot carrying |f|; exactly c when n = 1, inf at f = 0 when n > 1.
inline double secant_viscosity(double c, double f_abs, double f_ref, double n) {
  if (n == 1.0) return c;
  return std::max(c / std::pow(f_abs / f_ref, n - 1.0), 1e-300);  // the floor keeps make_step finite
}

// Viscosity of the trapezoidal mean fluidity of the two ends (exactly c for a linear dashpot).
inline double mean_viscosity(double c, double n, double c0, double c1) {
  if (n == 1.0) return c;
  return 2.0 / (1.0 / c0 + 1.0 / c1);
}

inline bool same_fluidity(double c0, double c1) {
  const double a = 1.0 / c0, b = 1.0 / c1;
  return std::abs(a - b) <= kPicardTolerance * std::max(a, b);
}

// Maxwell- and Kelvin-dashpot forces (N) of state s at displacement u.
template <int N> void dashpot_forces(const Body& b, const double* u, const State<N>& s, double* fm, double* fk) {
  for (int d = 0; d < N; ++d) {
    fm[d] = burgers::force(b.linear, u[d], s.uk[d], s.ud[d]);
    fk[d] = fm[d] - b.linear.k_k * s.uk[d];
  }
}

template <int N> double norm(const double* v) {
  double s = 0;
  for (int d = 0; d < N; ++d) s += v[d] * v[d];
  return std::sqrt(s);
}

template <int N> Viscosities secant(const Body& b, const double* u, const State<N>& s) {
  double fm[N], fk[N];
  dashpot_forces(b, u, s, fm, fk);
  return {secant_viscosity(b.linear.c_m, norm<N>(fm), b.f_ref, b.n_m),
          secant_viscosity(b.linear.c_k, norm<N>(fk), b.f_ref, b.n_k)};
}

// The exact step of the linear body with viscosities v, u from ua to ub over h.
template <int N>
StepOperator linear_step(const Body& b, const Viscosities& v, double h, const double* ua, const double* ub,
                         State<N>& s) {
  const Element e{b.linear.k_m, v.c_m, b.linear.k_k, v.c_k};
  const StepOperator op = burgers::make_step(e, h);
  for (int d = 0; d < N; ++d) burgers::advance(e, op, ua[d], ub[d], s.uk[d], s.ud[d]);
  return op;
}

// |a - b| / max(|a|, |b|, floor) for two force vectors. The floor (1e-3 F_ref) keeps a force hovering
// around zero (a new contact, a shear reversal) from asking for many substeps at DEM steps: below it a
// dashpot with n > 1 has at most 1e-3^(n-1) of its reference fluidity, so its flow, and the error made on
// it, are negligible.
template <int N> double relative_change(const double* a, const double* b, double floor) {
  double diff[N];
  for (int d = 0; d < N; ++d) diff[d] = a[d] - b[d];
  return norm<N>(diff) / std::max({norm<N>(a), norm<N>(b), floor});
}

// Advances s over h with u going linearly from u0 to u1. Returns the step operator of the last linear
// step taken (the end-of-step response to a change of u1, for Coulomb slip) and sets `substeps`.
// `linear_op`, when given, is make_step(b.linear, h), used for a linear body (callers cache it).
template <int N>
StepOperator step(const Body& b, double h, const double* u0, const double* u1, State<N>& s, int* substeps = nullptr,
                  const StepOperator* linear_op = nullptr) {
  if (b.is_linear()) {  // the `burgers` step itself
    if (substeps) *substeps = 1;
    if (!linear_op) return linear_step(b, {b.linear.c_m, b.linear.c_k}, h, u0, u1, s);
    for (int d = 0; d < N; ++d) burgers::advance(b.linear, *linear_op, u0[d], u1[d], s.uk[d], s.ud[d]);
    return *linear_op;
  }
  // Predictor over the whole step at the start viscosities: how much the dashpot forces change.
  const State<N> start = s;
  const Viscosities v0 = secant(b, u0, start);
  State<N> predicted = start;
  StepOperator op = linear_step(b, v0, h, u0, u1, predicted);
  double fm0[N], fk0[N], fm1[N], fk1[N];
  dashpot_forces(b, u0, start, fm0, fk0);
  dashpot_forces(b, u1, predicted, fm1, fk1);
  const double floor = kForceFloor * b.f_ref;
  const double change = std::max((b.n_m - 1.0) * relative_change<N>(fm0, fm1, floor),
                                 (b.n_k - 1.0) * relative_change<N>(fk0, fk1, floor));
  const int m = std::clamp(int(std::ceil(change / kSubstepChange)), 1, kMaxSubsteps);
  if (substeps) *substeps = m;
  if (change <= kNoCorrection) {  // the start viscosities are good to 1e-9 over the step (DEM steps)
    s = predicted;
    return op;
  }

  const double hs = h / m;
  for (int j = 0; j < m; ++j) {
    double ua[N], ub[N];
    for (int d = 0; d < N; ++d) {
      ua[d] = j == 0 ? u0[d] : u0[d] + (u1[d] - u0[d]) * (double(j) / m);
      ub[d] = j + 1 == m ? u1[d] : u0[d] + (u1[d] - u0[d]) * (double(j + 1) / m);
    }
    const State<N> x0 = s;
    const Viscosities vs = j == 0 ? v0 : secant(b, ua, x0);
    Viscosities used = vs;
    State<N> x = x0;
    if (m == 1) x = predicted;  // the predictor is this substep's first iterate
    else op = linear_step(b, used, hs, ua, ub, x);
    for (int it = 0; it < kMaxPicard; ++it) {
      const Viscosities ve = secant(b, ub, x);
      const Viscosities mean{mean_viscosity(b.linear.c_m, b.n_m, vs.c_m, ve.c_m),
                             mean_viscosity(b.linear.c_k, b.n_k, vs.c_k, ve.c_k)};
      if (same_fluidity(mean.c_m, used.c_m) && same_fluidity(mean.c_k, used.c_k)) break;
      used = mean;
      x = x0;
      op = linear_step(b, used, hs, ua, ub, x);
    }
    s = x;
  }
  return op;
}

// Zero contact force over h (the Maxwell spring is slack): the Maxwell dashpot does not move and the
// Kelvin spring pushes its Norton dashpot back. With y = k_k u_k, a = k_k/c_k, q = n_k - 1:
//   dy/dt = -a y (|y|/F_ref)^q  =>  d(|y|^-q)/dt = q a F_ref^-q  =>  y = y0 (1 + q a t (|y0|/F_ref)^q)^(-1/q),
// exact; q -> 0 gives y0 e^(-a t), the linear recovery (used as such for n_k = 1).
inline void recover_unloaded(const Body& b, double h, double& uk) {
  if (b.n_k == 1.0) return burgers::recover_unloaded(b.linear, h, uk);
  const double q = b.n_k - 1.0, y0 = std::abs(b.linear.k_k * uk);
  const double x = q * (b.linear.k_k / b.linear.c_k) * h * std::pow(y0 / b.f_ref, q);
  uk *= std::exp(-std::log1p(x) / q);
}

}  // namespace creepdem::burgers_powerlaw
