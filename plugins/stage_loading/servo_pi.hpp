// Integral action on top of the engine's proportional wall servo, the pure control math.
//
// The engine's servo moves the wall by v = G (setpoint - sigma), with G = relaxation * A / (k_wall * dt) and
// k_wall the summed stiffness of the wall's own contacts (PFC's rule; relaxation <= 1 keeps it stable against
// the stiff, immediate response of the contacts at the wall). The specimen behind those contacts is much
// softer, so with creep steps of ~1 s this P-only servo lags a creeping specimen by v / G, which is far more
// than 2% of the target (about 10% for a 10-layer block at 1 s steps).
// Fix: the setpoint handed to the servo is the target plus an integral of the error,
//   I += k_i e (each step),  setpoint = target + I,
// so the steady tracking error of a constant creep rate (or a linear ramp) is zero.
// Gain: in quasi-static terms the closed loop per step is e' = -a (e + I), I' = k_i e, with
// a = relaxation * K / k_wall and K the specimen's axial stiffness (including the platen contacts); it is
// critically damped at k_i = a / 4. K is measured as the secant F / (wall travel) since loading began.
#pragma once

#include <algorithm>
#include <cmath>

namespace creepdem::servo {

class IntegralServo {
 public:
  IntegralServo(double relaxation, double gain_factor) : relaxation_(relaxation), factor_(gain_factor) {}

  // One step: the measured stress, the target now, the wall's summed contact stiffness (N/m), the force on it
  // (N) and how far it has travelled since loading began (m, > 0 compressing). Returns the servo setpoint (Pa).
  double update(double sigma, double target, double k_wall, double force, double travel) {
    if (k_wall > 0 && force > 0 && travel > 0) {
      const double a = relaxation_ * (force / travel) / k_wall;
      gain_ = factor_ * 0.25 * std::min(a, 1.0);
    }
    integral_ += gain_ * (target - sigma);
    integral_ = std::max(integral_, -target);  // never ask the servo for tension
    return target + integral_;
  }
  double integral() const { return integral_; }
  double gain() const { return gain_; }

 private:
  double relaxation_, factor_;
  double integral_ = 0, gain_ = 0;
};

}  // namespace creepdem::servo
