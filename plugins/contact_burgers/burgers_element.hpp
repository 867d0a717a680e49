// One direction of a Burger's body, the pure math: a Maxwell body (spring k_m, dashpot c_m) in series
// with a Kelvin body (spring k_k parallel to dashpot c_k), driven by a prescribed displacement u(t).
//
// State x = (u_k, u_d): Kelvin displacement and Maxwell-dashpot displacement; the one force is
// F = k_m (u - u_k - u_d), and
//   du_k/dt = (F - k_k u_k) / c_k,   du_d/dt = F / c_m,
// i.e. dx/dt = A x + b u with A = [[-(k_m + k_k)/c_k, -k_m/c_k], [-k_m/c_m, -k_m/c_m]], b = (k_m/c_k, k_m/c_m).
//
// Over a step of length h with u linear from u0 to u1 the exact solution is
//   x1 = x0 + h phi1(A h) (A x0 + b u0) + h phi2(A h) b (u1 - u0),
// with phi1(z) = (e^z - 1)/z and phi2(z) = (e^z - 1 - z)/z^2. This increment form never subtracts two
// large particular solutions, so it stays accurate when h is tiny (DEM steps of 1e-7 s against time
// constants of 1e3 s) and when h is a sizeable fraction of the time constants (mass-scaled creep runs).
//
// The 2x2 matrix functions are evaluated in closed form from the eigenvalues (Sylvester's formula in
// Newton form, f(M) = f(m1) I + f[m1, m2] (M - m1 I)). Both eigenvalues are real, negative and distinct
// (the discriminant is a sum of squares plus 4 k_m^2/(c_k c_m) > 0). When they are so close that the divided
// difference f[m1, m2] would lose digits (always the case for tiny steps), a Taylor series with scaling and
// squaring is used instead; it is exact to round-off there because the eigenvalues are not spread out.
// A dashpot may be infinite (locked): then one eigenvalue is 0 and the same formulas hold.
#pragma once

#include <algorithm>
#include <cmath>

namespace creepdem::burgers {

// Largest shear force a contact of the Burger's family can carry under Coulomb slip: friction x F_n for an
// unbonded contact (0 while separated), friction x |F_n| for a bonded one, unbounded for a bond that never
// slips (bonded_friction = 0). Written so that friction = inf never makes inf * 0.
inline double coulomb_limit(double friction, double bonded_friction, bool bonded, double fn) {
  if (bonded && bonded_friction == 0.0) return HUGE_VAL;
  const double load = bonded ? std::abs(fn) : fn;  // fn >= 0 when unbonded
  return load > 0 ? friction * load : 0.0;
}

struct Element {
  double k_m, c_m;  // Maxwell spring (N/m) and dashpot (N s/m)
  double k_k, c_k;  // Kelvin spring (N/m) and dashpot (N s/m)
};

using Mat2 = double[2][2];

// phi1(z) = (e^z - 1)/z, accurate to round-off for every z (expm1 has no cancellation).
inline double phi1(double z) { return z == 0.0 ? 1.0 : std::expm1(z) / z; }

// phi2(z) = (e^z - 1 - z)/z^2; the closed form cancels for small |z|, so a series is used there.
inline double phi2(double z) {
  if (std::abs(z) < 1.0) {
    // sum_j z^j / (j + 2)!; phi2 > 0.36 for |z| < 1, so terms below 1e-18 are round-off.
    double sum = 0.0, term = 0.5;
    for (int j = 0; j < 24 && std::abs(term) > 1e-18; ++j) {
      sum += term;
      term *= z / double(j + 3);
    }
    return sum;
  }
  return (std::expm1(z) - z) / (z * z);
}

// What a step of length h does to any state: x1 = x0 + H (A x0 + b u0) + w (u1 - u0).
struct StepOperator {
  double H[2][2] = {{0, 0}, {0, 0}};  // h phi1(A h), s
  double w[2] = {0, 0};               // h phi2(A h) b, 1
  double k_eff = 0;                   // dF(end of step)/du(end of step) = k_m (1 - w0 - w1), N/m
  bool series = false;                // which evaluation was used (for tests)
};

namespace detail {

inline void matmul(const Mat2 a, const Mat2 b, Mat2 out) {
  const double r00 = a[0][0] * b[0][0] + a[0][1] * b[1][0], r01 = a[0][0] * b[0][1] + a[0][1] * b[1][1];
  const double r10 = a[1][0] * b[0][0] + a[1][1] * b[1][0], r11 = a[1][0] * b[0][1] + a[1][1] * b[1][1];
  out[0][0] = r00, out[0][1] = r01, out[1][0] = r10, out[1][1] = r11;
}

// phi1(M), phi2(M) by Taylor series on M / 2^s (norm <= 1/2) and the doubling formulas
// phi2(2Z) = (2 phi2 + phi1^2)/4, phi1(2Z) = phi1 (I + e^Z)/2, e^{2Z} = (e^Z)^2 (all commute).
inline void phi_series(const Mat2 M, Mat2 P1, Mat2 P2) {
  const double norm = std::max(std::abs(M[0][0]) + std::abs(M[0][1]), std::abs(M[1][0]) + std::abs(M[1][1]));
  int s = 0;
  if (norm > 0.5) s = std::ilogb(norm / 0.5) + 1;
  const double scale = std::ldexp(1.0, -s);
  Mat2 Z = {{M[0][0] * scale, M[0][1] * scale}, {M[1][0] * scale, M[1][1] * scale}};
  Mat2 pw = {{1, 0}, {0, 1}};  // Z^j
  double c1 = 1.0, c2 = 0.5;   // 1/(j+1)!, 1/(j+2)!
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) P1[r][c] = 0, P2[r][c] = 0;
  for (int j = 0; j < 30; ++j) {
    double size = 0;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        P1[r][c] += c1 * pw[r][c];
        P2[r][c] += c2 * pw[r][c];
        size = std::max(size, std::abs(c1 * pw[r][c]));
      }
    if (size < 1e-18 && j > 0) break;  // P1 is near the identity: terms below 1e-18 no longer count
    matmul(pw, Z, pw);
    c1 /= double(j + 2), c2 /= double(j + 3);
  }
  Mat2 E;  // e^Z = I + Z phi1(Z)
  matmul(Z, P1, E);
  E[0][0] += 1, E[1][1] += 1;
  for (int k = 0; k < s; ++k) {
    Mat2 sq1, ep1, ee;
    matmul(P1, P1, sq1);
    matmul(E, P1, ep1);
    matmul(E, E, ee);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        P2[r][c] = (2 * P2[r][c] + sq1[r][c]) / 4;
        P1[r][c] = (P1[r][c] + ep1[r][c]) / 2;
        E[r][c] = ee[r][c];
      }
  }
}

}  // namespace detail

// How make_step evaluates the matrix functions: `automatic` picks the accurate one; the others exist so
// tests can compare the two evaluations where both are valid.
enum class Method { automatic, closed_form, series };

// The step operator of element `e` over h >= 0 seconds.
inline StepOperator make_step(const Element& e, double h, Method method = Method::automatic) {
  // A in terms that stay finite when a dashpot is infinite (locked).
  const double a = (e.k_m + e.k_k) / e.c_k, off = e.k_m / e.c_k, d = e.k_m / e.c_m;
  const Mat2 M = {{-a * h, -off * h}, {-d * h, -d * h}};
  const double b[2] = {off, d};
  // Eigenvalues of A h: the discriminant as a sum of non-negative terms (no cancellation), the fast
  // root without cancellation, the slow one from the determinant h^2 d k_k / c_k; their gap is h sq.
  const double diff = a - d, sq = std::sqrt(diff * diff + 4 * off * d);
  const double m_fast = -0.5 * (a + d + sq) * h;
  const double m_slow = m_fast != 0.0 ? (d * (e.k_k / e.c_k) * h * h) / m_fast : 0.0;
  const double gap = sq * h;
  Mat2 P1, P2;
  StepOperator op;
  const bool closed = method == Method::automatic ? gap > 1e-4 * std::max(1.0, std::abs(m_fast))
                                                  : method == Method::closed_form;
  if (closed) {
    // Diagonal of M - m_fast I is h (sq -+ diff)/2; the difference form is rationalised where it cancels.
    const double s0 = diff > 0 ? 4 * off * d / (sq + diff) : sq - diff;
    const double s1 = diff < 0 ? 4 * off * d / (sq - diff) : sq + diff;
    const Mat2 shifted = {{0.5 * h * s0, M[0][1]}, {M[1][0], 0.5 * h * s1}};
    const double f1 = phi1(m_fast), f2 = phi2(m_fast);
    const double dd1 = (phi1(m_slow) - f1) / gap, dd2 = (phi2(m_slow) - f2) / gap;
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 2; ++c) {
        P1[r][c] = (r == c ? f1 : 0.0) + dd1 * shifted[r][c];
        P2[r][c] = (r == c ? f2 : 0.0) + dd2 * shifted[r][c];
      }
  } else {
    detail::phi_series(M, P1, P2);
    op.series = true;
  }
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) op.H[r][c] = h * P1[r][c];
    op.w[r] = h * (P2[r][0] * b[0] + P2[r][1] * b[1]);
  }
  op.k_eff = e.k_m * (1.0 - op.w[0] - op.w[1]);
  return op;
}

inline double force(const Element& e, double u, double u_k, double u_d) { return e.k_m * (u - u_k - u_d); }

// Advances (u_k, u_d) over the step for which `op` was made, with u going linearly from u0 to u1.
inline void advance(const Element& e, const StepOperator& op, double u0, double u1, double& u_k, double& u_d) {
  const double f0 = force(e, u0, u_k, u_d);
  const double rate_k = (f0 - e.k_k * u_k) / e.c_k, rate_d = f0 / e.c_m;  // A x0 + b u0
  const double du = u1 - u0;
  const double nk = u_k + op.H[0][0] * rate_k + op.H[0][1] * rate_d + op.w[0] * du;
  const double nd = u_d + op.H[1][0] * rate_k + op.H[1][1] * rate_d + op.w[1] * du;
  u_k = nk, u_d = nd;
}

// Zero force over h: the Maxwell spring is slack, its dashpot does not move, the Kelvin body recovers.
inline void recover_unloaded(const Element& e, double h, double& u_k) { u_k *= std::exp(-e.k_k * h / e.c_k); }

// Creep compliance J(t) = u(t)/F under a constant force applied at t = 0 (0 for t < 0).
inline double creep_compliance(const Element& e, double t) {
  if (t < 0) return 0.0;
  return 1.0 / e.k_m + t / e.c_m - std::expm1(-e.k_k * t / e.c_k) / e.k_k;
}

}  // namespace creepdem::burgers
