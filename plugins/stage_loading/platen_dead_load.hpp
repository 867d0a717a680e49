// A dead-load platen, the pure mechanics: the top platen as a small mass M_p pushed by the target force and
// held back by the specimen, integrated with the engine's own leapfrog (the wall drifts with the velocity set
// before each step) and PFC-style local damping alpha on its out-of-balance force:
//   F = F_target - F_contact,  F_d = F - alpha |F| sign(v),  v += dt F_d / M_p.
// Why not the engine's proportional servo (set_wall_servo): its gain is set from the stiffness of the contacts
// at the wall, i.e. it assumes the specimen answers within a step. A mass-scaled specimen answers only after its
// lowest period (hundreds of steps): the loop then oscillates, and under creep it lags by v/G (several % at
// 0.5-2 s steps). A dead load is a passive system: a mass on a damped network, stable for any delay, with the
// force error limited to the platen's own inertia M_p a (tiny: M_p is ~1/10 of one particle layer).
// M_p = k_wall (dt / safety)^2 keeps the platen on its contacts stable (omega_p dt = safety) for any step.
#pragma once

#include <cmath>

namespace creepdem::platen {

class DeadLoad {
 public:
  // Sets the platen mass for a new step size from the stiffness of the contacts on it (N/m).
  void set_step(double dt, double k_wall, double safety) {
    if (k_wall > 0) mass_ = k_wall * (dt / safety) * (dt / safety);
    dt_ = dt;
  }
  // One step; returns the platen speed along its normal (> 0: into the specimen).
  double update(double f_target, double f_contact, double alpha) {
    const double f = f_target - f_contact;
    const double s = v_ > 0 ? 1.0 : (v_ < 0 ? -1.0 : 0.0);
    if (mass_ > 0) v_ += dt_ * (f - alpha * std::abs(f) * s) / mass_;
    return v_;
  }
  double mass() const { return mass_; }
  double speed() const { return v_; }

 private:
  double mass_ = 0, dt_ = 0, v_ = 0;
};

}  // namespace creepdem::platen
