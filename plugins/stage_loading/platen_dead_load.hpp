// A dead-load platen, the pure mechanics: the top platen as a small mass M_p pushed by the target force and
// held back by the specimen, integrated with the engine's own leapfrog (the wall drifts with the velocity set
// before each step) and PFC-style local damping alpha on its out-of-balance force:
//   F = F_target - F_contact,  F_d = F - alpha |F| sign(v),  v += dt F_d / M_p.
// Why not the engine's proportional servo (set_wall_servo): its gain is set from the stiffness of the contacts
// at the wall, i.e. it assumes the specimen answers within a step. A mass-scaled specimen answers only after its
// lowest period (hundreds of steps): the loop then oscillates, and under creep it lags by v/G (several % at
// 0.5-2 s steps). A dead load is a passive system: a mass on a damped network, stable for any delay, with the
// force error limited to the platen's own inertia M_p a (tiny: M_p is ~1/10 of one particle layer).
// M_p = k_wall (dt / safety)^2 keeps the platen on its contacts stable (omega_p dt <= safety) for any step.
#pragma once

#include <algorithm>
#include <cmath>

namespace creepdem::platen {

class DeadLoad {
 public:
  // A new step size; k_floor (N/m) sets the mass while the platen has no contacts yet.
  void set_step(double dt, double safety, double k_floor) {
    dt_ = dt, safety_ = safety;
    mass_ = k_floor * (dt / safety) * (dt / safety);
  }
  // One step with the summed stiffness of the platen's contacts now (N/m); the mass only grows within a phase,
  // so a platen that meets stiffer contacts stays stable. Returns the speed along its normal (> 0: inward).
  double update(double f_target, double f_contact, double k_wall, double alpha) {
    mass_ = std::max(mass_, k_wall * (dt_ / safety_) * (dt_ / safety_));
    const double f = f_target - f_contact;
    const double s = v_ > 0 ? 1.0 : (v_ < 0 ? -1.0 : 0.0);
    if (mass_ > 0) v_ += dt_ * (f - alpha * std::abs(f) * s) / mass_;
    return v_;
  }
  double mass() const { return mass_; }
  double speed() const { return v_; }

 private:
  double mass_ = 0, dt_ = 0, safety_ = 0.5, v_ = 0;
};

}  // namespace creepdem::platen
