// Least-squares fits of creep curves, the pure math (no engine types): a straight line, and the four-parameter
// Burger's creep curve under a constant stress sigma applied at t = 0,
//   eps(t) = sigma [1/E1 + t/eta1 + (1 - exp(-E2 t / eta2)) / E2]  =  a + b t + c (1 - exp(-t / tau)),
// with a = sigma/E1, b = sigma/eta1, c = sigma/E2, tau = eta2/E2. For a fixed tau the model is linear in
// (a, b, c): solved exactly by the normal equations (columns scaled); tau is found by a scan over log(tau)
// followed by golden-section refinement of the residual sum of squares.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace creepdem::fit {

struct Line {
  double intercept = 0, slope = 0;
  size_t n = 0;
};

// Ordinary least squares y = intercept + slope x over the samples with x in [x0, x1].
inline Line line(const std::vector<double>& x, const std::vector<double>& y, double x0, double x1) {
  double sx = 0, sy = 0, n = 0;
  for (size_t k = 0; k < x.size(); ++k)
    if (x[k] >= x0 && x[k] <= x1) sx += x[k], sy += y[k], n += 1;
  Line out;
  out.n = size_t(n);
  if (n < 2) return out;
  const double mx = sx / n, my = sy / n;
  double sxx = 0, sxy = 0;
  for (size_t k = 0; k < x.size(); ++k)
    if (x[k] >= x0 && x[k] <= x1) sxx += (x[k] - mx) * (x[k] - mx), sxy += (x[k] - mx) * (y[k] - my);
  out.slope = sxx > 0 ? sxy / sxx : 0.0;
  out.intercept = my - out.slope * mx;
  return out;
}

struct Burgers {
  double a = 0, b = 0, c = 0, tau = 0;  // strain, 1/s, strain, s
  double sse = 0, r2 = 0;
  bool ok = false;
  double strain(double t) const { return a + b * t - c * std::expm1(-t / tau); }
  double rate(double t) const { return b + (c / tau) * std::exp(-t / tau); }
  // Mixture-level Burger's parameters for stress sigma (Pa): E1, E2 (Pa), eta1, eta2 (Pa*s).
  double E1(double sigma) const { return sigma / a; }
  double eta1(double sigma) const { return sigma / b; }
  double E2(double sigma) const { return sigma / c; }
  double eta2(double sigma) const { return tau * sigma / c; }
};

namespace detail {
// Best (a, b, c) for a fixed tau; returns the residual sum of squares.
inline double solve_fixed_tau(const std::vector<double>& t, const std::vector<double>& y, double tau, double tscale,
                              std::array<double, 3>& coef) {
  double A[3][3] = {{0}}, r[3] = {0};
  for (size_t k = 0; k < t.size(); ++k) {
    const double f[3] = {1.0, t[k] / tscale, -std::expm1(-t[k] / tau)};
    for (int i = 0; i < 3; ++i) {
      r[i] += f[i] * y[k];
      for (int j = 0; j < 3; ++j) A[i][j] += f[i] * f[j];
    }
  }
  // Gaussian elimination with partial pivoting on the 3x3 system.
  int idx[3] = {0, 1, 2};
  for (int col = 0; col < 3; ++col) {
    int piv = col;
    for (int row = col + 1; row < 3; ++row)
      if (std::abs(A[idx[row]][col]) > std::abs(A[idx[piv]][col])) piv = row;
    std::swap(idx[col], idx[piv]);
    const double d = A[idx[col]][col];
    if (std::abs(d) < 1e-300) return std::numeric_limits<double>::infinity();
    for (int row = col + 1; row < 3; ++row) {
      const double f = A[idx[row]][col] / d;
      for (int j = col; j < 3; ++j) A[idx[row]][j] -= f * A[idx[col]][j];
      r[idx[row]] -= f * r[idx[col]];
    }
  }
  double x[3];
  for (int col = 2; col >= 0; --col) {
    double s = r[idx[col]];
    for (int j = col + 1; j < 3; ++j) s -= A[idx[col]][j] * x[j];
    x[col] = s / A[idx[col]][col];
  }
  coef = {x[0], x[1] / tscale, x[2]};
  double sse = 0;
  for (size_t k = 0; k < t.size(); ++k) {
    const double e = y[k] - (coef[0] + coef[1] * t[k] - coef[2] * std::expm1(-t[k] / tau));
    sse += e * e;
  }
  return sse;
}
}  // namespace detail

// Fits samples (t >= 0, from the moment the stress was applied) with tau searched in [tau_min, tau_max].
inline Burgers burgers(const std::vector<double>& t, const std::vector<double>& y, double tau_min, double tau_max) {
  Burgers best;
  if (t.size() < 5 || t.size() != y.size() || !(tau_min > 0) || !(tau_max > tau_min)) return best;
  const double tscale = std::max(1e-300, *std::max_element(t.begin(), t.end()));
  std::array<double, 3> coef{};
  auto sse_at = [&](double log_tau) { return detail::solve_fixed_tau(t, y, std::exp(log_tau), tscale, coef); };
  const int scan = 80;
  const double l0 = std::log(tau_min), l1 = std::log(tau_max), step = (l1 - l0) / scan;
  int kbest = 0;
  double ebest = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= scan; ++k)
    if (double e = sse_at(l0 + k * step); e < ebest) ebest = e, kbest = k;
  // Golden section on the bracket around the best scan point.
  double lo = l0 + std::max(0, kbest - 1) * step, hi = l0 + std::min(scan, kbest + 1) * step;
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), f1 = sse_at(x1), f2 = sse_at(x2);
  for (int it = 0; it < 100 && hi - lo > 1e-10; ++it) {
    if (f1 < f2)
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = sse_at(x1);
    else
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = sse_at(x2);
  }
  const double ltau = f1 < f2 ? x1 : x2;
  best.sse = sse_at(ltau);
  best.tau = std::exp(ltau);
  best.a = coef[0], best.b = coef[1], best.c = coef[2];
  double mean = 0;
  for (double v : y) mean += v;
  mean /= double(y.size());
  double sst = 0;
  for (double v : y) sst += (v - mean) * (v - mean);
  best.r2 = sst > 0 ? 1.0 - best.sse / sst : 0.0;
  best.ok = std::isfinite(best.sse);
  return best;
}

}  // namespace creepdem::fit
