// The Weibull distribution of Eq. 3 (Ye et al. 2020), scaled to mean 1, the pure math.
//   f(u) = (m/u0) (u/u0)^(m-1) exp(-(u/u0)^m),   mean = u0 Gamma(1 + 1/m)
// so u0 = 1 / Gamma(1 + 1/m) keeps the mean of the factor at 1 (the nominal value unchanged on average).
// Inverse CDF: F(u) = 1 - exp(-(u/u0)^m)  =>  u = u0 (-ln(1 - U))^(1/m) for U uniform in [0, 1).
// CV = sqrt(Gamma(1 + 2/m) / Gamma(1 + 1/m)^2 - 1): 0.523 at m = 2, 0.229 at m = 5, 0.120 at m = 10.
#pragma once

#include <cmath>

namespace creepdem::weibull {

inline double scale_for_unit_mean(double m) { return 1.0 / std::tgamma(1.0 + 1.0 / m); }

inline double draw(double uniform01, double m) {
  return scale_for_unit_mean(m) * std::pow(-std::log1p(-uniform01), 1.0 / m);
}

inline double theory_cv(double m) {
  const double g1 = std::tgamma(1.0 + 1.0 / m);
  return std::sqrt(std::tgamma(1.0 + 2.0 / m) / (g1 * g1) - 1.0);
}

}  // namespace creepdem::weibull
