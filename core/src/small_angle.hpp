// cos and sin of a small angle (a spin times one time step), by their Taylor series to x^8: exact to rounding below
// 1e-2 rad, several times cheaper than libm's sincos, which took an eighth of the Hooke-box benchmark's time (perf,
// one thread) and, as Eigen's angle-axis, a tenth of an explicit creep run's (the clumps' rotation). Larger angles
// take libm's.
#pragma once

#include <cmath>

namespace creepdem {

constexpr double kSmallAngleLimit = 1e-2;  // rad: below it the series is exact to rounding

inline void small_angle_series(double x, double& c, double& s) {
  const double x2 = x * x;
  c = 1 - x2 * (1.0 / 2 - x2 * (1.0 / 24 - x2 * (1.0 / 720 - x2 * (1.0 / 40320))));
  s = x * (1 - x2 * (1.0 / 6 - x2 * (1.0 / 120 - x2 * (1.0 / 5040))));
}

inline void small_angle_cos_sin(double x, double& c, double& s) {
  if (std::abs(x) >= kSmallAngleLimit) {
    c = std::cos(x), s = std::sin(x);
    return;
  }
  small_angle_series(x, c, s);
}

}  // namespace creepdem
