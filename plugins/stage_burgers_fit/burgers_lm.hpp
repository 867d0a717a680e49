// Levenberg-Marquardt fit of the Burger's creep compliance (the pure math, no engine types):
//   J(t) = 1/E1 + t/eta1 + (1 - exp(-E2 t / eta2)) / E2  =  a + b t + c (1 - exp(-t / tau)),
// a = 1/E1, b = 1/eta1, c = 1/E2, tau = eta2/E2 (the retardation time). Units follow the data: J in 1/MPa and
// t in s give E in MPa and eta in MPa*s.
//
// The unknowns are theta = ln(a, b, c, tau): they stay positive, and a step in theta is a relative change,
// which keeps the four very different scales (1e-3 1/MPa against 1e-7 1/(MPa s)) well conditioned.
// Start: for fixed tau the model is linear in (a, b, c); a log scan of tau with the 3x3 normal equations gives
// a starting point close to the optimum, so LM only polishes (and cannot wander into a wrong local minimum
// of tau). Residuals are unweighted: the data were measured (or reconstructed) with a roughly constant
// relative error, and J varies by less than a factor of 10 over a test, so weighting changes little.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace creepdem::burgers_fit {

struct Fit {
  double a = 0, b = 0, c = 0, tau = 0;  // 1/MPa, 1/(MPa s), 1/MPa, s
  double sse = 0, r2 = 0;
  std::array<double, 4> rel_std_err{};  // relative standard errors of E1, eta1, E2, eta2 (from the covariance)
  int iterations = 0;
  bool converged = false;

  double E1() const { return 1.0 / a; }
  double eta1() const { return 1.0 / b; }
  double E2() const { return 1.0 / c; }
  double eta2() const { return tau / c; }
  double J(double t) const { return a + b * t - c * std::expm1(-t / tau); }
};

namespace detail {

// Solves the n x n system A x = r (A row-major, n <= 4) by Gaussian elimination with partial pivoting.
// Returns false when A is singular to working precision.
template <size_t N> bool solve(std::array<std::array<double, N>, N> A, std::array<double, N> r, std::array<double, N>& x) {
  for (size_t col = 0; col < N; ++col) {
    size_t piv = col;
    for (size_t row = col + 1; row < N; ++row)
      if (std::abs(A[row][col]) > std::abs(A[piv][col])) piv = row;
    if (!(std::abs(A[piv][col]) > 1e-300)) return false;
    std::swap(A[col], A[piv]);
    std::swap(r[col], r[piv]);
    for (size_t row = col + 1; row < N; ++row) {
      const double f = A[row][col] / A[col][col];
      for (size_t j = col; j < N; ++j) A[row][j] -= f * A[col][j];
      r[row] -= f * r[col];
    }
  }
  for (size_t col = N; col-- > 0;) {
    double s = r[col];
    for (size_t j = col + 1; j < N; ++j) s -= A[col][j] * x[j];
    x[col] = s / A[col][col];
  }
  return true;
}

inline double sse_of(const std::vector<double>& t, const std::vector<double>& y, double a, double b, double c,
                     double tau) {
  double s = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    const double e = y[k] - (a + b * t[k] - c * std::expm1(-t[k] / tau));
    s += e * e;
  }
  return s;
}

// Linear least squares for (a, b, c) at fixed tau; columns scaled by their largest value for conditioning.
inline bool linear_abc(const std::vector<double>& t, const std::vector<double>& y, double tau, double tmax,
                       std::array<double, 3>& abc) {
  std::array<std::array<double, 3>, 3> A{};
  std::array<double, 3> r{};
  for (size_t k = 0; k < t.size(); ++k) {
    const double f[3] = {1.0, t[k] / tmax, -std::expm1(-t[k] / tau)};
    for (int i = 0; i < 3; ++i) {
      r[i] += f[i] * y[k];
      for (int j = 0; j < 3; ++j) A[i][j] += f[i] * f[j];
    }
  }
  if (!solve<3>(A, r, abc)) return false;
  abc[1] /= tmax;
  return true;
}

}  // namespace detail

// Fits samples (t in s from the moment the load was applied, y = compliance). Needs >= 5 samples spanning
// a positive time. Returns converged = false when no positive-parameter starting point exists or LM stalls.
inline Fit fit(const std::vector<double>& t, const std::vector<double>& y) {
  Fit f;
  const size_t n = t.size();
  if (n < 5 || y.size() != n) return f;
  const double tmax = *std::max_element(t.begin(), t.end());
  if (!(tmax > 0)) return f;
  double dtmin = tmax;
  for (size_t k = 1; k < n; ++k)
    if (t[k] > t[k - 1]) dtmin = std::min(dtmin, t[k] - t[k - 1]);

  // 1) Starting point: scan tau over [dt_min / 10, 10 t_max] and keep the best all-positive (a, b, c).
  double best = std::numeric_limits<double>::infinity();
  const int scan = 120;
  const double l0 = std::log(dtmin / 10), l1 = std::log(10 * tmax);
  for (int k = 0; k <= scan; ++k) {
    const double tau = std::exp(l0 + (l1 - l0) * k / scan);
    std::array<double, 3> abc{};
    if (!detail::linear_abc(t, y, tau, tmax, abc) || abc[0] <= 0 || abc[1] <= 0 || abc[2] <= 0) continue;
    const double s = detail::sse_of(t, y, abc[0], abc[1], abc[2], tau);
    if (s < best) best = s, f.a = abc[0], f.b = abc[1], f.c = abc[2], f.tau = tau;
  }
  if (!std::isfinite(best)) return f;

  // 2) Levenberg-Marquardt on theta = ln(a, b, c, tau), Marquardt's diagonal scaling.
  std::array<double, 4> th = {std::log(f.a), std::log(f.b), std::log(f.c), std::log(f.tau)};
  double sse = best, lambda = 1e-3;
  std::vector<std::array<double, 4>> jac(n);
  std::vector<double> res(n);
  auto evaluate = [&](const std::array<double, 4>& p) {
    const double a = std::exp(p[0]), b = std::exp(p[1]), c = std::exp(p[2]), tau = std::exp(p[3]);
    for (size_t k = 0; k < n; ++k) {
      const double e = std::exp(-t[k] / tau);
      res[k] = y[k] - (a + b * t[k] + c * (1 - e));
      // d model / d ln(p) = p * d model / d p
      jac[k] = {a, b * t[k], c * (1 - e), -c * e * t[k] / tau};
    }
  };
  std::array<std::array<double, 4>, 4> JtJ{};
  for (f.iterations = 0; f.iterations < 200; ++f.iterations) {
    evaluate(th);
    JtJ = {};
    std::array<double, 4> g{};
    for (size_t k = 0; k < n; ++k)
      for (int i = 0; i < 4; ++i) {
        g[i] += jac[k][i] * res[k];
        for (int j = 0; j < 4; ++j) JtJ[i][j] += jac[k][i] * jac[k][j];
      }
    bool improved = false;
    double rel_change = 0;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      auto A = JtJ;
      for (int i = 0; i < 4; ++i) A[i][i] *= 1.0 + lambda;
      std::array<double, 4> step{};
      if (!detail::solve<4>(A, g, step)) {
        lambda *= 10;
        continue;
      }
      std::array<double, 4> trial{};
      for (int i = 0; i < 4; ++i) trial[i] = th[i] + step[i];
      const double s = detail::sse_of(t, y, std::exp(trial[0]), std::exp(trial[1]), std::exp(trial[2]), std::exp(trial[3]));
      if (std::isfinite(s) && s <= sse) {
        rel_change = (sse - s) / std::max(sse, 1e-300);
        th = trial, sse = s, improved = true;
        lambda = std::max(lambda / 10, 1e-12);
      } else {
        lambda *= 10;
      }
    }
    if (!improved || rel_change < 1e-14) {
      f.converged = true;  // no descent left: a (local) minimum to working precision
      break;
    }
  }
  f.a = std::exp(th[0]), f.b = std::exp(th[1]), f.c = std::exp(th[2]), f.tau = std::exp(th[3]);
  f.sse = sse;

  // Goodness of fit and parameter uncertainty (covariance s^2 (J^T J)^-1 at the optimum).
  double mean = 0;
  for (double v : y) mean += v;
  mean /= double(n);
  double sst = 0;
  for (double v : y) sst += (v - mean) * (v - mean);
  f.r2 = sst > 0 ? 1.0 - sse / sst : 0.0;
  evaluate(th);
  JtJ = {};
  for (size_t k = 0; k < n; ++k)
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) JtJ[i][j] += jac[k][i] * jac[k][j];
  const double s2 = n > 4 ? sse / double(n - 4) : 0.0;
  std::array<std::array<double, 4>, 4> cov{};  // of ln(a, b, c, tau)
  bool ok = true;
  for (int i = 0; i < 4 && ok; ++i) {
    std::array<double, 4> e{}, col{};
    e[i] = 1;
    ok = detail::solve<4>(JtJ, e, col);
    for (int j = 0; j < 4; ++j) cov[j][i] = s2 * col[j];
  }
  // ln E1 = -ln a, ln eta1 = -ln b, ln E2 = -ln c, ln eta2 = ln tau - ln c.
  const double v_eta2 = cov[3][3] + cov[2][2] - 2 * cov[2][3];
  const double var[4] = {cov[0][0], cov[1][1], cov[2][2], v_eta2};
  for (int i = 0; i < 4; ++i) f.rel_std_err[i] = ok ? std::sqrt(std::max(0.0, var[i])) : HUGE_VAL;
  return f;
}

}  // namespace creepdem::burgers_fit
