// How the loading stage advances the specimen by one step under a target platen stress: in static equilibrium
// (the engine's quasi-static solver), or dynamically with mass scaling and a dead-load (or servo) platen.
// Plugin-side code: it acts on the specimen only through the host API.
#pragma once
#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <vector>

#include "platen_dead_load.hpp"
#include "servo_pi.hpp"

namespace creepdem::loading {

struct Platens {
  int top = -1, bottom = -1;
  double area = 0, h0 = 0;
};

// Compressive stress on a platen (the particles push it against its normal), Pa.
inline double platen_stress(const StageContext& ctx, int wall, double area, creepdem_wall_state* out = nullptr) {
  creepdem_wall_state st{};
  ctx.check(ctx.api->get_wall(ctx.h, wall, &st), "get_wall");
  if (out) *out = st;
  return -(st.force[0] * st.normal[0] + st.force[1] * st.normal[1] + st.force[2] * st.normal[2]) / area;
}

// Platen gap (top above bottom along the bottom's normal), m.
inline double platen_gap(const creepdem_wall_state& t, const creepdem_wall_state& b) {
  return (t.point[0] - b.point[0]) * b.normal[0] + (t.point[1] - b.point[1]) * b.normal[1] +
         (t.point[2] - b.point[2]) * b.normal[2];
}

// Platen gap of the specimen now, m.
inline double platen_gap_now(const StageContext& ctx, const Platens& p) {
  creepdem_wall_state t{}, b{};
  ctx.check(ctx.api->get_wall(ctx.h, p.top, &t), "get_wall");
  ctx.check(ctx.api->get_wall(ctx.h, p.bottom, &b), "get_wall");
  return platen_gap(t, b);
}

// The next step of a phase with `left` seconds to go: dt, or all that is left when dt would leave a sliver of
// under a quarter step.
inline double next_step(double dt, double left) {
  const double step = std::min(dt, left);
  return left - step < 0.25 * step ? left : step;
}

class Stepper {
 public:
  virtual ~Stepper() = default;
  // A new phase with step `dt`; `fine` marks the ramps (and the settling start of a hold).
  virtual void begin_phase(double dt, bool fine) = 0;
  // One step whose target stress at its end is `target_end` (and `target_begin` at its start).
  virtual void step(double target_begin, double target_end) = 0;
  virtual void finish() = 0;
  virtual void report(const StageContext& ctx) const = 0;
  // Needs a settling period at the fine step before a hold at the coarse one.
  virtual bool needs_settling() const = 0;
  // What a checkpoint inside the stage must keep of the stepper (its statistics); a stepper with state the
  // host cannot restore (the dynamic one: platen motion, servo integral, scaled masses) is not resumable.
  virtual bool resumable() const { return false; }
  // The platen gap the strain is measured from, once a release (release_time) has moved it.
  virtual void set_reference_height(double h0) = 0;
  virtual std::vector<double> save() const { return {}; }
  virtual void restore(const std::vector<double>&) {}
};

// Static equilibrium at the end of every step (api->quasi_static_step): no inertia, no mass scaling; the step
// is limited by accuracy only (the contact laws integrate each step exactly for a displacement ramp).
class QuasiStatic final : public Stepper {
 public:
  QuasiStatic(const StageContext& ctx, const Platens& p) : ctx_(ctx), p_(p) {}
  void begin_phase(double dt, bool) override { dt_ = dt; }
  void step(double, double target_end) override {
    double stats[3] = {0, 0, 0};
    const int rc = ctx_.api->quasi_static_step(ctx_.h, dt_, p_.top, target_end, p_.area, stats);
    ctx_.check(rc, "quasi_static_step");
    cg_total_ += stats[0];
    cg_max_ = std::max(cg_max_, stats[0]);
    residual_max_ = std::max(residual_max_, stats[1]);
    released_ += stats[2];
    ++steps_;
  }
  void finish() override {}
  void report(const StageContext& ctx) const override {
    ctx.set_result("quasi_static_steps", double(steps_));
    ctx.set_result("quasi_static_cg_iterations_mean", steps_ ? cg_total_ / double(steps_) : 0.0);
    ctx.set_result("quasi_static_cg_iterations_max", cg_max_);
    ctx.set_result("quasi_static_residual_max_n", residual_max_);
    ctx.set_result("quasi_static_contacts_released", released_);
    ctx.set_result("inertia_warning", 0.0);
  }
  bool needs_settling() const override { return false; }
  void set_reference_height(double h0) override { p_.h0 = h0; }
  bool resumable() const override { return true; }
  std::vector<double> save() const override {
    return {cg_total_, cg_max_, residual_max_, released_, double(steps_)};
  }
  void restore(const std::vector<double>& s) override {
    if (s.size() != 5) throw StageError("loading: the resume state of the quasi-static stepper is damaged");
    cg_total_ = s[0], cg_max_ = s[1], residual_max_ = s[2], released_ = s[3], steps_ = size_t(s[4]);
  }

 private:
  const StageContext& ctx_;
  Platens p_;
  double dt_ = 1, cg_total_ = 0, cg_max_ = 0, residual_max_ = 0, released_ = 0;
  size_t steps_ = 0;
};

// Explicit dynamics with mass (density) scaling: each phase's masses make its step `safety` x the critical
// step (factor (dt / (safety dt_crit))^2 against the masses found; restored by finish()). Velocities are kept
// when masses change: that happens only after a settling period at the lighter masses, when the motion left
// is the quasi-static creep flow, whose velocity does not depend on mass. The top platen is a dead load
// (platen_dead_load.hpp) or the engine's servo with integral action (servo_pi.hpp).
class Dynamic final : public Stepper {
 public:
  struct Options {
    double safety = 0.8, dt_crit = 0, k_particle = 0, alpha = 0.7, platen_safety = 0.5;
    double relaxation = 0.5, integral = 1.0, max_travel = 1e-4, stress = 0;
    bool dead_load = true;
  };
  Dynamic(const StageContext& ctx, const Platens& p, const Options& o)
      : ctx_(ctx), p_(p), o_(o), pi_(o.relaxation, o.integral) {}

  void begin_phase(double dt, bool fine) override {
    set_mass_factor(std::max(1.0, std::pow(dt / (o_.safety * o_.dt_crit), 2)));
    (fine ? mass_fine_ : mass_coarse_) = ctx_.api->mass_scale(ctx_.h);
    fine_ = fine;
    ctx_.check(ctx_.api->set_timestep(ctx_.h, dt), "set_timestep");
    creepdem_wall_state tw{};
    ctx_.check(ctx_.api->get_wall(ctx_.h, p_.top, &tw), "get_wall");
    platen_.set_step(dt, o_.platen_safety, std::max(tw.stiffness, o_.k_particle));

    vmax_ = o_.max_travel * p_.h0 / dt;
    // Growing steps (dt_growth) begin a phase every few % of growth: one line per doubling is enough.
    if (fine == logged_fine_ && dt < 2 * logged_dt_ && dt > 0.5 * logged_dt_) return;
    logged_dt_ = dt, logged_fine_ = fine;
    char msg[256];
    std::snprintf(
        msg, sizeof msg,
        "loading: dynamic phase, dt %.4g s, masses x %.4g, platen on %.4g N/m of contacts, platen mass %.4g kg", dt,
        factor_, tw.stiffness, platen_.mass());
    ctx_.log(msg);
  }
  void step(double target_begin, double) override {
    creepdem_wall_state tw{}, bw{};
    const double s = platen_stress(ctx_, p_.top, p_.area, &tw);
    if (o_.dead_load) {
      const double v =
          std::clamp(platen_.update(target_begin * p_.area, s * p_.area, tw.stiffness, o_.alpha), -vmax_, vmax_);
      const double vel[3] = {v * tw.normal[0], v * tw.normal[1], v * tw.normal[2]};
      ctx_.check(ctx_.api->set_wall_velocity(ctx_.h, p_.top, vel), "platen velocity");
    } else {
      ctx_.check(ctx_.api->get_wall(ctx_.h, p_.bottom, &bw), "get_wall");
      const double set = pi_.update(s, target_begin, tw.stiffness, s * p_.area, p_.h0 - platen_gap(tw, bw));
      ctx_.check(
          ctx_.api->set_wall_servo(ctx_.h, p_.top, std::max(set, 1e-9 * o_.stress), p_.area, o_.relaxation, vmax_),
          "servo");
    }
    ctx_.run_steps(1);
    ++steps_;
    if (!fine_) platen_mass_coarse_ = platen_.mass();
  }
  void finish() override {
    const double zero[3] = {0, 0, 0};
    ctx_.check(ctx_.api->set_wall_servo(ctx_.h, p_.top, 0, 1, 1, 1), "servo off");
    ctx_.check(ctx_.api->set_wall_velocity(ctx_.h, p_.top, zero), "platen at rest");
    set_mass_factor(1.0);
  }
  void report(const StageContext& ctx) const override {
    const double base = ctx.api->mass_scale(ctx.h);
    ctx.set_result("critical_timestep_s", o_.dt_crit);
    ctx.set_result("mass_scale_ramp", mass_fine_ / base);
    ctx.set_result("mass_scale_hold", mass_coarse_ / base);
    ctx.set_result("platen_mass_hold_kg", platen_mass_coarse_);
    ctx.set_result("loading_steps", double(steps_));
  }
  bool needs_settling() const override { return true; }
  void set_reference_height(double h0) override { p_.h0 = h0; }

 private:
  void set_mass_factor(double f) {
    if (std::abs(f / factor_ - 1.0) > 1e-12) ctx_.check(ctx_.api->scale_masses(ctx_.h, f / factor_), "scale_masses");
    factor_ = f;
  }
  const StageContext& ctx_;
  Platens p_;
  Options o_;
  creepdem::servo::IntegralServo pi_;
  creepdem::platen::DeadLoad platen_;
  double factor_ = 1, vmax_ = 1, mass_fine_ = 1, mass_coarse_ = 1, platen_mass_coarse_ = 0;
  bool fine_ = true, logged_fine_ = true;
  double logged_dt_ = 0;
  uint64_t steps_ = 0;
};

}  // namespace creepdem::loading
