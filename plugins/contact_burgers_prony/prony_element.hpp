// One direction of a generalised Burger's body, the pure math of the `burgers_prony` contact: a Maxwell
// body (spring k_m, dashpot c_m) in series with up to kMaxKelvin Kelvin bodies (k_i parallel to c_i), a
// discrete retardation spectrum (Prony series of the creep compliance), driven by a prescribed
// displacement u(t):
//   J(t) = 1/k_m + t/c_m + sum_i (1 - exp(-t k_i/c_i)) / k_i.
//
// State x = (u_1 .. u_N, u_d) of the "moving" parts (an element whose dashpot is infinite never moves
// from 0 and is left out). With F = k_m (u - sum x):
//   du_i/dt = (F - k_i u_i)/c_i,  du_d/dt = F/c_m,   i.e.  dx/dt = -(L + a 1^T) x + a u,
// with a_j = k_m/c_j and L = diag(k_i/c_i, 0). Over a step of length h with u linear from u0 to u1 the
// exact solution is, as for the two-element body (burgers_element.hpp),
//   x1 = x0 + H (A x0 + a u0) + w (u1 - u0),  H = h phi1(A h),  w = h phi2(A h) a,  A = -(L + a 1^T).
// A is similar to a symmetric matrix: with S = diag(sqrt(a)), S^-1 (L + a 1^T) S = L + v v^T, v = sqrt(a)
// (positive definite: real, positive, distinct-or-not eigenvalues mu_j, orthonormal eigenvectors Q). So
//   phi(A h) = S Q diag(phi(-mu_j h)) Q^T S^-1,  w = h S Q diag(phi2(-mu_j h)) Q^T v,
// with the eigenpairs from cyclic Jacobi rotations, which find the eigenvalues of such scaled
// positive definite matrices to high relative accuracy (the slow Maxwell mode is many orders of magnitude
// below the fast Kelvin ones), and phi1, phi2 of each scalar accurate for every argument. Checked
// against RK4 (test_contact_extensions): the state increment of a step is within 1e-11 of itself for
// steps from 1e-7 s to 1e5 s with retardation times from 1 s to 3e4 s (asserted < 1e-9).
#pragma once

#include "../contact_burgers/burgers_element.hpp"

#include <cmath>

namespace creepdem::prony {

constexpr int kMaxKelvin = 4;
constexpr int kMaxState = kMaxKelvin + 1;

struct Body {
  double k_m = 0, c_m = HUGE_VAL;         // Maxwell spring (N/m), dashpot (N s/m; inf: locked)
  int kelvin = 0;                         // number of Kelvin bodies given
  double k[kMaxKelvin] = {}, c[kMaxKelvin] = {};  // their springs (N/m) and dashpots (N s/m; inf: absent)
};

// The step operator over h, in the body's own variable order (u_1 .. u_N, u_d); `moving[j]` says which
// variables move (finite dashpot); the others are untouched.
struct StepOperator {
  int n = 0;                                // moving variables
  int index[kMaxState] = {};                // their positions in (u_1 .. u_kMaxKelvin, u_d)
  double H[kMaxState][kMaxState] = {};      // h phi1(A h), s
  double w[kMaxState] = {};                 // h phi2(A h) a, 1
  double k_eff = 0;                         // dF/du at the end of the step, k_m (1 - sum w), N/m
};

namespace detail {

// Eigen-decomposition of the symmetric positive definite n x n matrix M (destroyed): eigenvalues in mu,
// eigenvectors in the columns of Q. Cyclic Jacobi with the relative off-diagonal test
// |M_pq| <= 1e-16 sqrt(M_pp M_qq) (Demmel & Veselic 1992: then the eigenvalues have small relative errors).
inline void jacobi(int n, double M[kMaxState][kMaxState], double mu[kMaxState], double Q[kMaxState][kMaxState]) {
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) Q[i][j] = i == j ? 1.0 : 0.0;
  for (int sweep = 0; sweep < 60; ++sweep) {
    bool rotated = false;
    for (int p = 0; p < n; ++p)
      for (int q = p + 1; q < n; ++q) {
        const double mpq = M[p][q], mpp = M[p][p], mqq = M[q][q];
        if (std::abs(mpq) <= 1e-16 * std::sqrt(std::abs(mpp * mqq))) continue;
        rotated = true;
        // The rotation that zeroes M_pq (t = tan of its angle, the smaller root); the diagonal is updated
        // as M_pp - t M_pq, M_qq + t M_pq, which keeps small eigenvalues to high relative accuracy.
        const double theta = (mqq - mpp) / (2 * mpq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1));
        const double cs = 1 / std::sqrt(t * t + 1), sn = t * cs;
        for (int k = 0; k < n; ++k) {
          if (k == p || k == q) continue;
          const double mkp = M[k][p], mkq = M[k][q];
          M[k][p] = M[p][k] = cs * mkp - sn * mkq;
          M[k][q] = M[q][k] = sn * mkp + cs * mkq;
        }
        M[p][p] = mpp - t * mpq, M[q][q] = mqq + t * mpq;
        M[p][q] = M[q][p] = 0.0;
        for (int k = 0; k < n; ++k) {
          const double qkp = Q[k][p], qkq = Q[k][q];
          Q[k][p] = cs * qkp - sn * qkq, Q[k][q] = sn * qkp + cs * qkq;
        }
      }
    if (!rotated) break;
  }
  for (int i = 0; i < n; ++i) mu[i] = M[i][i];
}

}  // namespace detail

inline StepOperator make_step(const Body& b, double h) {
  StepOperator op;
  double a[kMaxState], lam[kMaxState];
  for (int i = 0; i < b.kelvin; ++i)
    if (std::isfinite(b.c[i])) op.index[op.n] = i, a[op.n] = b.k_m / b.c[i], lam[op.n] = b.k[i] / b.c[i], ++op.n;
  if (std::isfinite(b.c_m)) op.index[op.n] = kMaxKelvin, a[op.n] = b.k_m / b.c_m, lam[op.n] = 0.0, ++op.n;
  const int n = op.n;
  if (n == 0) {
    op.k_eff = b.k_m;
    return op;
  }
  double v[kMaxState], M[kMaxState][kMaxState], mu[kMaxState], Q[kMaxState][kMaxState];
  for (int i = 0; i < n; ++i) v[i] = std::sqrt(a[i]);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) M[i][j] = v[i] * v[j] + (i == j ? lam[i] : 0.0);
  detail::jacobi(n, M, mu, Q);
  // phi1 - 1 = z phi2 (z = -mu h) rather than phi1: for small steps Q diag(phi1) Q^T is the identity
  // plus a small part, which would drown in the round-off of Q Q^T; this way it is computed on its own.
  double g1[kMaxState], f2[kMaxState], qv[kMaxState];
  for (int j = 0; j < n; ++j) {
    f2[j] = burgers::phi2(-mu[j] * h), g1[j] = -mu[j] * h * f2[j];
    qv[j] = 0;
    for (int i = 0; i < n; ++i) qv[j] += Q[i][j] * v[i];  // (Q^T v)_j
  }
  double sum_w = 0;
  for (int r = 0; r < n; ++r) {
    double wr = 0;
    for (int c = 0; c < n; ++c) {
      double s = 0;
      for (int j = 0; j < n; ++j) s += Q[r][j] * g1[j] * Q[c][j];
      op.H[r][c] = h * ((r == c ? 1.0 : 0.0) + v[r] * s / v[c]);  // h (I + S Q (phi1 - 1) Q^T S^-1)
    }
    for (int j = 0; j < n; ++j) wr += Q[r][j] * f2[j] * qv[j];
    op.w[r] = h * v[r] * wr;
    sum_w += op.w[r];
  }
  op.k_eff = b.k_m * (1.0 - sum_w);
  return op;
}

// The whole state (u_1 .. u_kMaxKelvin, u_d); absent elements stay 0.
struct State {
  double x[kMaxState] = {};
};

inline double force(const Body& b, double u, const State& s) {
  double sum = 0;
  for (int i = 0; i < kMaxState; ++i) sum += s.x[i];
  return b.k_m * (u - sum);
}

// Advances s over the step for which `op` was made, with u going linearly from u0 to u1.
inline void advance(const Body& b, const StepOperator& op, double u0, double u1, State& s) {
  const double f0 = force(b, u0, s);
  double rate[kMaxState];
  for (int r = 0; r < op.n; ++r) {
    const int i = op.index[r];
    rate[r] = i == kMaxKelvin ? f0 / b.c_m : (f0 - b.k[i] * s.x[i]) / b.c[i];  // A x0 + a u0
  }
  double next[kMaxState];
  for (int r = 0; r < op.n; ++r) {
    double d = op.w[r] * (u1 - u0);
    for (int c = 0; c < op.n; ++c) d += op.H[r][c] * rate[c];
    next[r] = s.x[op.index[r]] + d;
  }
  for (int r = 0; r < op.n; ++r) s.x[op.index[r]] = next[r];
}

// The end-of-step displacement moved by `du` (Coulomb slip): each moving state follows by w du.
inline void shift_end(const StepOperator& op, double du, State& s) {
  for (int r = 0; r < op.n; ++r) s.x[op.index[r]] += op.w[r] * du;
}

// Zero force over h: the Maxwell dashpot does not move, each Kelvin body recovers on its own.
inline void recover_unloaded(const Body& b, double h, State& s) {
  for (int i = 0; i < b.kelvin; ++i) s.x[i] *= std::exp(-b.k[i] * h / b.c[i]);
}

// Creep compliance J(t) under a constant force applied at t = 0.
inline double creep_compliance(const Body& b, double t) {
  if (t < 0) return 0.0;
  double j = 1.0 / b.k_m + t / b.c_m;
  for (int i = 0; i < b.kelvin; ++i)
    if (std::isfinite(b.c[i])) j -= std::expm1(-b.k[i] * t / b.c[i]) / b.k[i];
  return j;
}

}  // namespace creepdem::prony
