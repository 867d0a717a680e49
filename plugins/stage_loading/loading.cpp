// Stage `loading`: the uniaxial compression creep test (section 3.3 of Ye et al. 2020).
//
// Boundary: the side walls (xmin, xmax, ymin, ymax) are disabled (unconfined); the bottom platen is fixed; the
// top platen carries the target compressive stress over the nominal area A = lx ly (blackboard "box"; else the
// particles' x-y extent). Gravity is switched off (the specimen's weight is 0.1% of the load, and a mass-scaled
// weight would be absurd).
// The test starts at rest: free spheres' and clumps' velocities are zeroed (the preparation may leave them
// moving; clumps through the host's stop_clumps, ABI 1.1). On an older host, which cannot stop clumps, the dynamic
// integrator refuses to start while they move by more than 1e-3 diameters per step (result
// kinetic_energy_left_in_clumps_j).
// Schedule (time from the start of loading): a linear ramp 0 -> stress over ramp_time, the hold at stress for
// `duration`; with recovery > 0, an unloading ramp (ramp_time) down to a seating stress (seating_fraction x
// stress, so the platen stays on the specimen) held for `recovery`. With release_time > 0 (a seated start) the
// specimen first stands unconfined under the seating stress for that long, the ramp goes from the seating stress
// to the load, and strain and time are measured from the end of the release (see the release below).
//
// Time integration (`integrator`, steppers.hpp):
//   quasi_static (default): static equilibrium at the end of every step (the engine's quasi_static_step, the top
//     platen load-controlled). No inertia and no mass scaling; the step is limited by accuracy only: adaptive
//     in the holds (step_tolerance, up to dt = 600 s by default), or fixed at dt with step_tolerance: 0.
//     Ramps take ramp_steps steps (default 20), the first of them in ramp_refine + 1 pieces (default 3: 1/4,
//     1/4, 1/2): the specimen springs back there (its packing's forces, held by the side walls until t = 0)
//     and the platen's contacts close, and a plain first step left the strain of creep_validation (quick)
//     0.64% off that of 200 ramp steps to the end of the ramp (+8.6% at 1.5 s); refined, within 0.6% from
//     1.5 s on, for 6 more factorisations (bench/README.md).
//   dynamic: explicit steps with mass scaling, each phase's masses making its step `safety` x the critical step.
//     Ramps use dt_ramp = ramp_time / ramp_steps (default: ~5 lowest periods of the specimen, so the load goes
//     on quasi-statically), holds dt (default 0.5 s), the first settle_time (default ramp_time) of a hold still
//     at dt_ramp; or, with dt_growth > 0, hold steps growing with the time since the load went on (dt_growth x t,
//     up to dt; see growing_phase). Local damping (default 0.7) on the particles and the platen. The top platen
//     is a dead load (platen_control = dead_load: a small damped mass under the target force) or the engine's
//     proportional servo with integral action (servo); see platen_dead_load.hpp for why the dead load is the
//     default.
//     Inertia guard: the largest difference between the top and bottom platen forces in the hold, over the
//     load (platen_force_imbalance_max: the specimen's net inertial force, which a steady creep drift does not
//     have); above imbalance_warn (default 0.05) the stage warns (inertia_warning = 1). Measured against the
//     quasi-static curve (largest strain difference over the hold): 0.035 -> 0.31% (creep_validation default,
//     dt_growth 3e-5), 0.038 -> 0.5% (bonded block, dt_growth 3e-4), 0.064 -> 1.8% (block, 3e-3), 0.22 -> 11%
//     (block, 1e-2), 1.5 -> 71% (creep_validation quick, dt 0.5 s); bench/README.md. Kinetic / stored energy is
//     reported and logged above energy_ratio_warn, but it was the guard until 2026-12-19 and cried wolf: with
//     growing steps the masses grow with t^2 and so does the kinetic energy of the steady drift (0.083 in the
//     default run within 0.31%), while it stayed under 1e-3 in the block run 1.8% off. The lowest period grows
//     with the specimen's height (a bonded FCC block 14 diameters high: ~600 steps at safety 0.5); a full 80 mm
//     specimen of 1 mm spheres needs ~5x smaller steps than the default one for the same accuracy.
//
// Checkpoints (quasi-static): after every sample the stage puts its position in the schedule and what it has
// gathered on the blackboard (Resume, "loading_resume") and calls the host's safe point (api->checkpoint), where
// the runner may write a checkpoint; a resumed run continues from there, with results identical to an
// uninterrupted run (tests/test_resume.cpp). The dynamic integrator has no safe points: its platen and servo
// state live in this plugin and its masses are scaled, so a run killed in a dynamic loading stage redoes it.
//
// Output: axial strain = (h0 - h(t)) / h0 with h the platen gap (compressive > 0), the stress measured on the top
// platen, every output_interval (ramps: ramp_output_interval, default ramp_time / 20) into curves.csv (curve name
// param) and the HDF5 series (ctx record), and on the blackboard for postprocess ("creep_curve"):
//   "creep_time_s", "creep_strain", "creep_stress_pa": the samples;
//   "creep_schedule" = [stress_pa, ramp_time_s, hold_s, unload_ramp_s, recovery_s, h0_m, area_m2,
//                       temperature_c, seating_stress_pa (with recovery), start_stress_pa and its strain from the
//                       packed height (seated start; else 0, 0)].
// Results: the platen stress deviation over the hold (max and rms |sigma - target| / target over every step),
// top/bottom platen force imbalance, time steps, mass scale factors and energy ratios (dynamic) or solver
// statistics (quasi-static), the final strain.
#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "steppers.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;
using creepdem::loading::platen_gap;
using creepdem::loading::platen_gap_now;
using creepdem::loading::next_step;
using creepdem::loading::platen_stress;

double nominal_area(const StageContext& ctx) {
  if (ctx.number("area") > 0) return ctx.number("area");
  if (ctx.has_array("box")) {
    const auto b = ctx.array("box");
    if (b.size() >= 2 && b[0] > 0 && b[1] > 0) return b[0] * b[1];
  }
  const size_t n = ctx.api->particle_count(ctx.h);
  const double* x = ctx.api->positions(ctx.h);
  const double* r = ctx.api->radii(ctx.h);
  if (n == 0) throw StageError("loading: no particles");
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (size_t p = 0; p < n; ++p)
    for (int d = 0; d < 2; ++d)
      lo[d] = std::min(lo[d], x[3 * p + d] - r[p]), hi[d] = std::max(hi[d], x[3 * p + d] + r[p]);
  return (hi[0] - lo[0]) * (hi[1] - lo[1]);
}

double mean_diameter(const StageContext& ctx) {
  const size_t n = ctx.api->particle_count(ctx.h);
  const double* r = ctx.api->radii(ctx.h);
  double sum = 0;
  for (size_t p = 0; p < n; ++p) sum += 2 * r[p];
  return n ? sum / double(n) : 0.0;
}

// Where a checkpointed loading stage was (blackboard array "loading_resume"): the phase of the schedule and its
// last step, the adaptive step's state, the hold's statistics so far and the stepper's; the samples so far are
// in creep_time_s, creep_strain and creep_stress_pa. Empty once the stage has finished.
struct Resume {
  double phase = 0, k = 0, done = 0, dt = 0, strain = 0, rate = 0, rate_valid = 0, since_sample = 0;
  double t_start = 0, h0 = 0, max_dev = 0, sum_dev2 = 0, n_dev = 0, imbalance_max = 0;
  std::vector<double> stepper;

  double* fields[14] = {&phase, &k, &done, &dt, &strain, &rate, &rate_valid, &since_sample,
                        &t_start, &h0, &max_dev, &sum_dev2, &n_dev, &imbalance_max};
  Resume() = default;
  Resume(const Resume&) = delete;

  bool load(const StageContext& ctx) {
    if (!ctx.has_array("loading_resume")) return false;
    const auto v = ctx.array("loading_resume");
    if (v.empty()) return false;
    if (v.size() < 14)
      throw StageError("loading: the resume state on the blackboard is damaged (" + std::to_string(v.size()) +
                       " values; expected 14 and the stepper's)");
    for (size_t i = 0; i < 14; ++i) *fields[i] = v[i];
    stepper.assign(v.begin() + 14, v.end());
    return true;
  }
  void store(const StageContext& ctx, const std::vector<double>& ts, const std::vector<double>& eps,
             const std::vector<double>& sig) {
    if (!std::isfinite(rate)) rate = 0, rate_valid = 0;
    else rate_valid = 1;
    std::vector<double> v;
    for (double* f : fields) v.push_back(*f);
    v.insert(v.end(), stepper.begin(), stepper.end());
    ctx.set_array("loading_resume", v);
    ctx.set_array("creep_time_s", ts);
    ctx.set_array("creep_strain", eps);
    ctx.set_array("creep_stress_pa", sig);
  }
  static void clear(const StageContext& ctx) { ctx.set_array("loading_resume", {}); }
};

struct Loading {
  static constexpr const char* name = "loading";
  static constexpr const char* version = "1.2.0";
  static constexpr const char* summary = "uniaxial compression creep test under a constant platen stress";
  static constexpr const char* reads = "contacts,walls";
  static constexpr const char* writes = "creep_curve";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("stress", "Pa", 0.6e6, 1.0, 1e10, "target axial stress (compressive)"),
      creepdem::number_param("ramp_time", "s", 10.0, 1e-9, 1e7, "time to reach the stress (linear ramp)"),
      creepdem::number_param("duration", "s", 10800.0, 0.0, 1e9, "hold time at the stress (3 h)"),
      creepdem::number_param("recovery", "s", 0.0, 0.0, 1e9, "recovery time after unloading (0: no unloading)"),
      creepdem::number_param("seating_fraction", "1", 0.01, 1e-6, 0.5,
                             "seating stress during the release and the recovery / stress"),
      creepdem::number_param("release_time", "s", 0.0, 0.0, 1e9,
                             "time the specimen stands unconfined under the seating stress before the ramp, "
                             "the strain zeroed at its end (0: none, the ramp starts as the side walls come off)"),
      creepdem::text_param("integrator", "quasi_static", "quasi_static or dynamic (explicit, mass-scaled)"),
      creepdem::number_param("dt", "s", 0.0, 0.0, 1e5,
                             "step of the hold and recovery; the largest step when adaptive (0: 600 s adaptive "
                             "quasi-static, 30 s fixed quasi-static, 0.5 s dynamic)"),
      creepdem::number_param("step_tolerance", "1", 0.1, 0.0, 1.0,
                             "quasi-static: largest relative change of the creep rate from one hold step to the "
                             "next, which sets the adaptive step (0: fixed steps of dt)"),
      creepdem::number_param("step_floor", "1", 0.05, 0.0, 1.0,
                             "quasi-static, adaptive: smallest hold step as a fraction of the time since the hold "
                             "began"),
      creepdem::number_param("ramp_steps", "1", 0, 0, 1e9,
                             "steps per ramp (0: 20 quasi-static; dynamic: ~5 lowest periods of the specimen)"),
      creepdem::number_param("ramp_refine", "1", 2, 0, 20,
                             "quasi-static: the ramp's first step in ramp_refine + 1 pieces, each twice the one "
                             "before"),
      creepdem::number_param("settle_time", "s", 0.0, 0.0, 1e9,
                             "dynamic: start of a hold at the ramp's step (0: ramp_time; none with dt_growth)"),
      creepdem::number_param("dt_growth", "1", 0.0, 0.0, 0.1,
                             "dynamic: hold steps of dt_growth x the time since the load went on, from the ramp's "
                             "step up to dt (0: fixed steps of dt)"),
      creepdem::number_param("safety", "1", 0.8, 1e-3, 1.0, "dynamic: time step / critical time step"),
      creepdem::number_param("local_damping", "1", 0.7, 0.0, 0.99, "dynamic: PFC local damping coefficient"),
      creepdem::text_param("platen_control", "dead_load", "dynamic: dead_load or servo"),
      creepdem::number_param("platen_safety", "1", 0.5, 1e-3, 1.5, "dynamic, dead load: omega_platen x dt"),
      creepdem::number_param("servo_relaxation", "1", 0.5, 1e-6, 1.0, "dynamic, servo: error fraction per step"),
      creepdem::number_param("servo_integral", "1", 1.0, 0.0, 10.0, "dynamic, servo: integral gain / critical"),
      creepdem::number_param("servo_max_strain_step", "1", 1e-4, 1e-12, 1.0,
                             "dynamic: cap on platen travel per step / h0"),
      creepdem::number_param("imbalance_warn", "1", 0.05, 0.0, 1e9,
                             "dynamic: warn when the top and bottom platen forces differ by more than this "
                             "fraction of the load in the hold (the specimen's net inertial force)"),
      creepdem::number_param("energy_ratio_warn", "1", 1e-3, 0.0, 1e9,
                             "dynamic: log a note above this kinetic/stored energy (not the guard: a steady creep "
                             "drift has kinetic energy too)"),
      creepdem::number_param("area", "m^2", 0.0, 0.0, 1e6, "loaded area (0: lx ly from the blackboard 'box')"),
      creepdem::number_param("stress_fault_deviation", "1", 0.25, 1e-6, 1e9,
                             "stop when the platen stress in the hold is off its target by more than this fraction"),
      creepdem::number_param("output_interval", "s", 30.0, 1e-9, 1e9, "sampling interval of the hold/recovery"),
      creepdem::number_param("ramp_output_interval", "s", 0.0, 0.0, 1e9,
                             "sampling interval of the ramps and the settle (0: ramp_time / 20)"),
      creepdem::number_param("safe_point_samples", "1", 10, 1, 1e9,
                             "quasi-static: samples between the stage's safe points (where a checkpoint may be "
                             "written); each drops the solver's sparse factor so that a resumed run computes the "
                             "same numbers, which costs a factorisation: a large specimen wants few"),
      creepdem::text_param("curve", "simulated", "curve name in curves.csv"),
  };

  static void run(StageContext& ctx) {
    const auto* api = ctx.api;
    void* h = ctx.h;
    const double stress = ctx.number("stress"), ramp_time = ctx.number("ramp_time"), hold = ctx.number("duration");
    const double recovery = ctx.number("recovery"), seating = ctx.number("seating_fraction") * stress;
    const double out_dt = ctx.number("output_interval"), temperature = api->temperature_c(h);
    const std::string curve = ctx.text("curve"), integrator = ctx.text("integrator");
    const bool quasi_static = integrator == "quasi_static";
    if (!quasi_static && integrator != "dynamic")
      throw StageError("loading: integrator must be 'quasi_static' or 'dynamic', got '" + integrator + "'");
    if (quasi_static && !CREEPDEM_HOST_HAS(api, quasi_static_step))
      throw StageError("loading: this engine has no quasi-static solver; use integrator: dynamic");

    creepdem::loading::Platens pl{api->find_wall(h, "top"), api->find_wall(h, "bottom"), nominal_area(ctx), 0};
    if (pl.top < 0 || pl.bottom < 0) throw StageError("loading: needs walls named 'top' and 'bottom' (clumps stage)");
    for (const char* side : {"xmin", "xmax", "ymin", "ymax"})
      if (int s = api->find_wall(h, side); s >= 0) ctx.check(api->set_wall_enabled(h, s, 0), "disable side wall");
    const double zero[3] = {0, 0, 0};
    for (int wall : {pl.bottom, pl.top}) {
      ctx.check(api->set_wall_servo(h, wall, 0, 1, 1, 1), "servo off");
      ctx.check(api->set_wall_velocity(h, wall, zero), "platen at rest");
    }
    ctx.check(api->set_gravity(h, zero), "gravity off");
    // A run resumed from a checkpoint inside this stage finds where it was on the blackboard (see Resume).
    Resume resume;
    const bool resuming = resume.load(ctx);
    // The test starts at rest: motion left over from the preparation would be multiplied by the mass scaling
    // (1e10 and more) into a blow-up. Free spheres and clumps are stopped here; what is left moving (clumps on
    // a host without stop_clumps) is reported.
    const double ke_before = api->kinetic_energy(h);
    double clump_speed = 0;  // fastest clump member left moving
    if (!resuming) {
      const size_t n = api->particle_count(h);
      double* v = api->velocities(h);
      const int32_t* clump = api->clump_ids(h);
      // A host of ABI 1.1 stops the clumps too; an older one leaves them moving, which is measured.
      if (CREEPDEM_HOST_HAS(api, stop_clumps)) ctx.check(api->stop_clumps(h), "stop_clumps");
      for (size_t p = 0; p < n; ++p) {
        if (clump[p] < 0)
          v[3 * p] = v[3 * p + 1] = v[3 * p + 2] = 0.0;
        else
          clump_speed = std::max(clump_speed, std::hypot(v[3 * p], v[3 * p + 1], v[3 * p + 2]));
      }
    }
    if (!resuming) {
      ctx.set_result("kinetic_energy_at_start_j", ke_before);
      ctx.set_result("kinetic_energy_left_in_clumps_j", api->kinetic_energy(h));
    }
    pl.h0 = resuming ? resume.h0 : platen_gap_now(ctx, pl);
    if (!(pl.h0 > 0)) throw StageError("loading: the top platen is not above the bottom one");

    // Steps and the stepper.
    const double step_tolerance = ctx.number("step_tolerance");
    const bool adaptive = quasi_static && step_tolerance > 0;
    const double dt_hold = ctx.number("dt") > 0 ? ctx.number("dt") : (quasi_static ? (adaptive ? 600.0 : 30.0) : 0.5);
    double period_steps = 0;
    std::unique_ptr<creepdem::loading::Stepper> stepper;
    uint64_t ramp_steps = uint64_t(std::llround(ctx.number("ramp_steps")));
    if (quasi_static) {
      if (ramp_steps == 0) ramp_steps = 20;
      stepper = std::make_unique<creepdem::loading::QuasiStatic>(ctx, pl);
    } else {
      creepdem::loading::Dynamic::Options o;
      o.safety = ctx.number("safety");
      o.alpha = ctx.number("local_damping");
      o.platen_safety = ctx.number("platen_safety");
      o.relaxation = ctx.number("servo_relaxation");
      o.integral = ctx.number("servo_integral");
      o.max_travel = ctx.number("servo_max_strain_step");
      o.stress = stress;
      o.dead_load = ctx.text("platen_control") == "dead_load";
      if (!o.dead_load && ctx.text("platen_control") != "servo")
        throw StageError("loading: platen_control must be 'dead_load' or 'servo', got '" + ctx.text("platen_control") +
                         "'");
      ctx.check(api->set_local_damping(h, o.alpha), "local damping");
      // Critical step as found; Weibull-heterogeneous contacts may be stiffer than their model's set 0, which
      // is all the engine's estimate looks at.
      o.dt_crit = api->critical_timestep(h);
      if (!(o.dt_crit > 0) || !std::isfinite(o.dt_crit))
        throw StageError(std::string("loading: no critical time step (no contacts?) ") + api->last_error(h));
      if (ctx.has_array("heterogeneity")) {
        const auto het = ctx.array("heterogeneity");
        if (het.size() >= 4 && het[3] > 1) o.dt_crit /= std::sqrt(het[3]);
      }
      const size_t n = api->particle_count(h);
      const double* m = api->masses(h);
      double msum = 0;
      for (size_t p = 0; p < n; ++p) msum += m[p];
      o.k_particle = n ? msum / double(n) / (o.dt_crit * o.dt_crit) : 0.0;  // the platen's fallback stiffness
      period_steps = 40.0 * (pl.h0 / mean_diameter(ctx)) * (0.5 / o.safety);
      if (ramp_steps == 0) ramp_steps = uint64_t(std::ceil(std::max(100.0, 5 * period_steps)));
      // Motion left over from the preparation keeps its speed when the masses grow; at mass-scaled steps it
      // moves the clumps by v dt per step (1e4 times more than at the preparation's step).
      if (clump_speed * ramp_time / double(ramp_steps) > 1e-3 * mean_diameter(ctx)) {
        char msg[400];
        std::snprintf(msg, sizeof msg,
                      "loading: clumps still move at up to %.3g m/s from the preparation, %.3g diameters per "
                      "mass-scaled step; this host cannot stop clumps (no stop_clumps: ABI before 1.1), so the "
                      "dynamic integrator would tear the specimen apart: end the preparation at rest or use "
                      "integrator: quasi_static",
                      clump_speed, clump_speed * ramp_time / double(ramp_steps) / mean_diameter(ctx));
        throw StageError(msg);
      }
      stepper = std::make_unique<creepdem::loading::Dynamic>(ctx, pl, o);
    }
    const double dt_ramp = ramp_time / double(ramp_steps);
    const double growth = quasi_static ? 0.0 : ctx.number("dt_growth");
    if (quasi_static && ctx.number("dt_growth") > 0)
      throw StageError("loading: dt_growth is for integrator: dynamic (the quasi-static steps adapt by "
                       "step_tolerance)");
    double dt_grown = 0;  // the largest growing step taken

    // Release (release_time > 0, a seated start): the specimen stands unconfined under the seating stress for
    // release_time before the ramp, which then goes from the seating stress to the load; the strain and the test's
    // clock start at its end, as a laboratory specimen's gauges are zeroed once it is seated. Why: without it the
    // side walls come off at t = 0 and the specimen springs back from its packing's forces while the platen
    // carries almost nothing, and at that load its height is set by loose clumps under the platen, whose
    // quasi-static position is not unique. Measured on creep_validation (quick, released under 1% of the load):
    // springback -2.3e-5 with the quasi-static solver's spin tie of 1e-4 (the default), -7.5e-5 with 1e-7,
    // -2.7e-4 with none, -5.7e-5 explicit; without a release, ties of 1e-4 and 1e-7 give curves 2.6% apart at
    // 10 s and 0.67% at 3 h. Seated under 20% of the load, the two ties agree within 0.53% at every sample, and
    // the converged explicit curve is within 1.3% of the quasi-static one from 1 s on (2.3% at 0.25 s; the
    // seated state, too, depends a little on the path; bench/README.md). Quasi-static steps from dt_ramp / 4,
    // doubling (after the springback only the Burger's elements move); explicit steps of dt_ramp at the ramp's
    // masses.
    const double release = ctx.number("release_time");
    const double ramp_from = release > 0 ? seating : 0.0;
    double seating_strain = 0;  // of a seated start, from the packed height (a resumed run finds it saved)
    if (resuming && ctx.has_array("loading_seating_strain") && !ctx.array("loading_seating_strain").empty())
      seating_strain = ctx.array("loading_seating_strain")[0];
    if (release > 0 && !resuming) {
      double done = 0, dt = quasi_static ? 0.25 * dt_ramp : dt_ramp;
      uint64_t steps = 0;
      while (done < release * (1 - 1e-12)) {
        const double step = next_step(dt, release - done);
        stepper->begin_phase(step, true);
        stepper->step(seating, seating);
        done += step, ++steps;
        if (quasi_static) dt *= 2;
      }
      const double h_released = platen_gap_now(ctx, pl);
      seating_strain = (pl.h0 - h_released) / pl.h0;
      ctx.set_array("loading_seating_strain", {seating_strain});  // for a resumed run
      ctx.set_result("release_strain", seating_strain);
      ctx.set_result("release_steps", double(steps));
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "loading: released for %.4g s under %.4g MPa (%llu steps): strain %.4g from the packed height; "
                    "the test's strain is measured from here",
                    release, seating * 1e-6, static_cast<unsigned long long>(steps), seating_strain);
      ctx.log(msg);
      pl.h0 = h_released;
      stepper->set_reference_height(pl.h0);
    }

    // Sampling.
    const double t_start = resuming ? resume.t_start : api->time(h);
    const double total = ramp_time + hold + (recovery > 0 ? ramp_time + recovery : 0.0);
    std::vector<double> ts, eps, sig;
    double max_dev = 0, sum_dev2 = 0, imbalance_max = 0, ratio_max = 0, ratio_sum = 0, ratio_last = 0;
    size_t n_dev = 0, n_ratio = 0;
    if (resuming) {
      ts = ctx.array("creep_time_s"), eps = ctx.array("creep_strain"), sig = ctx.array("creep_stress_pa");
      max_dev = resume.max_dev, sum_dev2 = resume.sum_dev2, imbalance_max = resume.imbalance_max;
      n_dev = size_t(resume.n_dev);
      stepper->restore(resume.stepper);
      char msg[200];
      std::snprintf(msg, sizeof msg, "loading: resumed at t = %.17g s of the test (phase %d, step %d, %zu samples)",
                    api->time(h) - t_start, int(resume.phase), int(resume.k), ts.size());
      ctx.log(msg);
    }
    // A safe point (quasi-static only: the dynamic stepper's platen and servo state is not restorable): the
    // position in the schedule and everything gathered so far go on the blackboard, and the host may write a
    // checkpoint.
    const bool can_checkpoint = stepper->resumable() && CREEPDEM_HOST_HAS(api, checkpoint);
    auto safe_point = [&](int phase_index, uint64_t k, double done, double dt_next, double strain, double rate,
                          double since_sample) {
      // Every safe_point_samples-th sample (ts counts the samples, and a resumed run restores it).
      if (!can_checkpoint || ts.size() % uint64_t(ctx.number("safe_point_samples")) != 0) return;
      Resume r;
      r.phase = phase_index, r.k = double(k), r.done = done, r.dt = dt_next, r.strain = strain, r.rate = rate;
      r.since_sample = since_sample, r.t_start = t_start, r.h0 = pl.h0;
      r.max_dev = max_dev, r.sum_dev2 = sum_dev2, r.n_dev = double(n_dev), r.imbalance_max = imbalance_max;
      r.stepper = stepper->save();
      r.store(ctx, ts, eps, sig);
      ctx.check(api->checkpoint(h), "checkpoint");
    };
    const char* names[] = {"time_s",           "strain",           "stress_pa",       "target_pa",
                           "bottom_stress_pa", "kinetic_energy_j", "stored_energy_j", "mass_scale"};
    const char* units[] = {"s", "1", "Pa", "Pa", "Pa", "J", "J", "1"};
    auto sample = [&](double target, bool in_hold) {
      const double t = api->time(h) - t_start;
      creepdem_wall_state tw{}, bw{};
      const double s = platen_stress(ctx, pl.top, pl.area, &tw), sb = platen_stress(ctx, pl.bottom, pl.area, &bw);
      const double strain = (pl.h0 - platen_gap(tw, bw)) / pl.h0;
      const double ke = api->kinetic_energy(h), se = api->stored_energy(h);
      if (in_hold && se > 0 && !quasi_static) {
        ratio_last = ke / se;
        ratio_max = std::max(ratio_max, ratio_last), ratio_sum += ratio_last, ++n_ratio;
      }
      ts.push_back(t), eps.push_back(strain), sig.push_back(s);
      ctx.check(api->add_curve_row(h, curve.c_str(), t, s * 1e-6, temperature, strain), "add_curve_row");
      const double row[] = {t, strain, s, target, sb, ke, se, api->mass_scale(h)};
      ctx.check(api->record(h, 8, names, units, row), "record");
      char msg[160];
      std::snprintf(msg, sizeof msg, "loading: t = %.0f s, strain = %.3e, stress = %.4f MPa", t, strain, s * 1e-6);
      ctx.progress(total > 0 ? std::min(1.0, t / total) : 1.0, msg);
    };

    // After a step of a hold: the platen stress against its target, step k of the phase.
    auto check_hold = [&](double target, uint64_t k) {
      const double s = platen_stress(ctx, pl.top, pl.area), sb = platen_stress(ctx, pl.bottom, pl.area);
      const double dev = std::abs(s - target) / stress;
      max_dev = std::max(max_dev, dev), sum_dev2 += dev * dev, ++n_dev;
      // A platen that cannot hold its target is a numerical fault, not a result: stop with where and why.
      if (dev > ctx.number("stress_fault_deviation")) {
        // The state as it is, to inspect (HDF5 and VTK, as any snapshot).
        const bool saved = api->snapshot(h, "servo_fault") == 0;
        char msg[500];
        std::snprintf(msg, sizeof msg,
                      "loading: the top platen cannot hold the target stress: %.4g Pa against %.4g Pa (%.0f%% off, "
                      "limit stress_fault_deviation = %.0f%%) at t = %.6g s of the test (step %llu of this phase of "
                      "the hold); the specimen may have failed or the platen control is unstable (try a smaller dt "
                      "or integrator: quasi_static)%s",
                      s, target, 100 * dev, 100 * ctx.number("stress_fault_deviation"), api->time(h) - t_start,
                      static_cast<unsigned long long>(k),
                      saved ? "; the state is in snapshot_servo_fault_step<N>.h5 in the output folder" : "");
        throw StageError(msg);
      }
      imbalance_max = std::max(imbalance_max, std::abs(s - sb) / stress);
    };

    // Runs `duration` seconds at step `dt`, the target following target_of(time since the phase began).
    // The schedule's phases are numbered in order; a resumed run skips those it had done and continues the one
    // it was in from the step after its last safe point.
    int phase_count = 0;
    const auto skipped = [&](int index) { return resuming && index < int(resume.phase); };
    const auto resumed = [&](int index) { return resuming && index == int(resume.phase); };

    // With refine_start (quasi-static ramps), the first step is taken in ramp_refine + 1 pieces, each twice as
    // long as the one before: that is where the platen's contacts form and the specimen springs back from its
    // packing's forces once the side walls are off, the one place in a ramp where the response is not linear
    // over a step.
    const int refine = quasi_static ? int(std::lround(ctx.number("ramp_refine"))) : 0;
    auto phase = [&](double duration, double dt, bool fine, double interval, bool in_hold, bool refine_start,
                     auto target_of) {
      const int index = phase_count++;
      if (duration <= 0 || skipped(index)) return;
      stepper->begin_phase(dt, fine);
      const uint64_t n = uint64_t(std::ceil(duration / dt - 1e-9));
      const uint64_t every = std::max<uint64_t>(1, uint64_t(std::llround(interval / dt)));
      for (uint64_t k = resumed(index) ? uint64_t(resume.k) + 1 : 1; k <= n; ++k) {
        const double target = target_of(double(k) * dt);
        if (k == 1 && refine_start && refine > 0) {
          double t0 = 0;
          for (int i = refine; i >= 0; --i) {
            const double t1 = dt * std::ldexp(1.0, -i);
            stepper->begin_phase(t1 - t0, fine);
            stepper->step(target_of(t0), target_of(t1));
            t0 = t1;
          }
          stepper->begin_phase(dt, fine);
        } else {
          stepper->step(target_of(double(k - 1) * dt), target);
        }
        if (in_hold) check_hold(target, k);
        if (k % every == 0 || k == n) {
          sample(target, in_hold);
          safe_point(index, k, 0, dt, 0, NAN, 0);
        }
      }
    };

    // Quasi-static hold or recovery at a constant target with steps set by accuracy: the contact laws integrate
    // a step exactly for a displacement that is linear over it, so the error of a step grows with how much the
    // creep rate bends within it. The step starts at the ramp's and is scaled by step_tolerance / (relative
    // change of the creep rate over the last step), by at most 1.5x up and 2x down, within [dt_ramp, dt_hold]
    // and never below step_floor x the time since the phase began: small while the Kelvin elements retard,
    // large once the creep is steady. A sample is written at least every
    // output_interval, and more often (every step, output_interval / 10 apart at least) while the steps are small.
    auto adaptive_phase = [&](double duration, double target, bool in_hold) {
      const int index = phase_count++;
      if (duration <= 0 || skipped(index)) return;
      auto strain_now = [&] { return (pl.h0 - platen_gap_now(ctx, pl)) / pl.h0; };
      double dt = dt_ramp, done = 0, since_sample = 0, strain = strain_now(), rate = NAN;
      uint64_t k0 = 0;
      if (resumed(index)) {
        dt = resume.dt, done = resume.done, since_sample = resume.since_sample, strain = resume.strain;
        rate = resume.rate_valid ? resume.rate : NAN, k0 = uint64_t(resume.k);
      }
      for (uint64_t k = k0 + 1; done < duration * (1 - 1e-12); ++k) {
        const double step = next_step(dt, duration - done);
        stepper->begin_phase(step, false);
        stepper->step(target, target);
        done += step, since_sample += step;
        if (in_hold) check_hold(target, k);
        const double strain_next = strain_now(), rate_next = (strain_next - strain) / step;
        double factor = 1.5;
        if (std::isfinite(rate)) {
          const double change = std::abs(rate_next - rate) / std::max({std::abs(rate_next), std::abs(rate), 1e-300});
          factor = std::clamp(step_tolerance / std::max(change, 1e-12), 0.5, 1.5);
        }
        strain = strain_next, rate = rate_next;
        // Never below step_floor x the time since the phase began: creep at time t is carried by retardation
        // times of order t, and the rate of a specimen jumps a little whenever a rattler or a loose clump
        // moves, which alone would keep halving the step (seen: 437 steps instead of 65 for one seed).
        const double floor = std::min(dt_hold, std::max(dt_ramp, ctx.number("step_floor") * done));
        dt = std::clamp(dt * factor, floor, std::max(dt_ramp, dt_hold));
        const bool last = done >= duration * (1 - 1e-12);
        if (last || since_sample >= std::min(out_dt, std::max(step, out_dt / 10)) * (1 - 1e-9)) {
          sample(target, in_hold);
          since_sample = 0;
          safe_point(index, k, done, dt, strain, rate, since_sample);
        }
      }
    };

    // Dynamic hold or recovery with growing steps: dt = dt_growth x the time since the load went on (`since`
    // at the phase's start), within [dt_ramp, dt_hold], held for blocks of 5% of that time (the masses grow by
    // 10% from one block to the next). The lowest period (a few hundred steps) is then a fixed fraction of the
    // time, as the creep's own time scale is (retardation times of order t carry the creep at time t), so the
    // inertial lag stays a fixed small fraction while the step grows 1000-fold over a 3 h test: more accurate
    // early and cheaper late than one fixed step. A sample at each block's end until blocks exceed
    // output_interval, then every output_interval.
    auto growing_phase = [&](double duration, double since, double target, bool in_hold) {
      const int index = phase_count++;
      if (duration <= 0 || skipped(index)) return;
      double done = 0, since_sample = 0;
      uint64_t k = 0;
      while (done < duration * (1 - 1e-12)) {
        const double t = since + done;
        const double dt = std::clamp(growth * t, dt_ramp, std::max(dt_ramp, dt_hold));
        const double left = duration - done;
        uint64_t n = std::max<uint64_t>(1, uint64_t(std::llround(std::max(dt, 0.05 * t) / dt)));
        if (double(n) * dt > left - 0.25 * dt) n = uint64_t(std::ceil(left / dt - 1e-9));  // the last block
        stepper->begin_phase(dt, false);
        dt_grown = std::max(dt_grown, dt);
        for (uint64_t i = 1; i <= n; ++i) {
          stepper->step(target, target);
          ++k, done += dt, since_sample += dt;
          if (in_hold) check_hold(target, k);
          if (since_sample >= out_dt * (1 - 1e-9)) sample(target, in_hold), since_sample = 0;
        }
        if (since_sample > 0) sample(target, in_hold), since_sample = 0;
      }
    };

    // Ramps sample at least every step; finer than ramp_time / 20 shows the ramp's transients (e.g. an explicit
    // run's vibration after the side walls come off at t = 0, bench/README.md).
    const double ramp_out_dt =
        ctx.number("ramp_output_interval") > 0 ? ctx.number("ramp_output_interval") : ramp_time / 20;
    if (!resuming) sample(ramp_from, false);
    phase(ramp_time, dt_ramp, true, ramp_out_dt, false, true,
          [&](double t) { return ramp_from + (stress - ramp_from) * std::min(1.0, t / ramp_time); });
    // Dynamic: the first part of the hold at the ramp's step, so the ramp's elastic motion dies out (several
    // lowest periods) before the masses grow by (dt / dt_ramp)^2.
    // Growing steps need none: their masses grow a few % at a time.
    const double settle_time = ctx.number("settle_time") > 0 ? ctx.number("settle_time") : (growth > 0 ? 0 : ramp_time);
    const double settle = stepper->needs_settling() ? std::min(hold, settle_time) : 0.0;
    phase(settle, dt_ramp, true, ramp_out_dt, true, false, [&](double) { return stress; });
    if (adaptive) adaptive_phase(hold - settle, stress, true);
    else if (growth > 0) growing_phase(hold - settle, ramp_time + settle, stress, true);
    else phase(hold - settle, dt_hold, false, out_dt, true, false, [&](double) { return stress; });
    if (recovery > 0) {
      phase(ramp_time, dt_ramp, true, ramp_out_dt, false, true,
            [&](double t) { return stress + (seating - stress) * std::min(1.0, t / ramp_time); });
      const double settle_r = std::min(recovery, settle);
      phase(settle_r, dt_ramp, true, ramp_out_dt, false, false, [&](double) { return seating; });
      if (adaptive) adaptive_phase(recovery - settle_r, seating, false);
      else if (growth > 0) growing_phase(recovery - settle_r, ramp_time + settle_r, seating, false);
      else phase(recovery - settle_r, dt_hold, false, out_dt, false, false, [&](double) { return seating; });
    }
    stepper->finish();
    Resume::clear(ctx);

    ctx.set_array("creep_time_s", ts);
    ctx.set_array("creep_strain", eps);
    ctx.set_array("creep_stress_pa", sig);
    ctx.set_array("creep_schedule", {stress, ramp_time, hold, recovery > 0 ? ramp_time : 0.0, recovery, pl.h0, pl.area,
                                     temperature, recovery > 0 ? seating : 0.0, ramp_from, seating_strain});
    ctx.set_result_text("loading_integrator", integrator);
    ctx.set_result("loading_stress_pa", stress);
    ctx.set_result("loading_area_m2", pl.area);
    ctx.set_result("specimen_height_initial_m", pl.h0);
    ctx.set_result("timestep_ramp_s", dt_ramp);
    ctx.set_result("timestep_hold_s", dt_hold);
    ctx.set_result("timestep_adaptive", adaptive ? 1.0 : 0.0);
    if (growth > 0) ctx.set_result("timestep_growth", growth), ctx.set_result("timestep_hold_largest_s", dt_grown);
    ctx.set_result("ramp_steps", double(ramp_steps));
    ctx.set_result("servo_max_rel_deviation_hold", max_dev);
    ctx.set_result("servo_rms_rel_deviation_hold", n_dev ? std::sqrt(sum_dev2 / double(n_dev)) : 0.0);
    ctx.set_result("platen_force_imbalance_max", imbalance_max);
    ctx.set_result("strain_end_of_hold", [&] {
      for (size_t k = ts.size(); k-- > 0;)
        if (ts[k] <= ramp_time + hold + 1e-9) return eps[k];
      return 0.0;
    }());
    stepper->report(ctx);
    if (!quasi_static) {
      ctx.set_result("lowest_period_estimate_hold_s", period_steps * (growth > 0 ? dt_grown : dt_hold));
      ctx.set_result("kinetic_to_stored_energy_max", ratio_max);
      ctx.set_result("kinetic_to_stored_energy_mean", n_ratio ? ratio_sum / double(n_ratio) : 0.0);
      ctx.set_result("kinetic_to_stored_energy_end", ratio_last);
      const double imbalance_warn = ctx.number("imbalance_warn"), energy_warn = ctx.number("energy_ratio_warn");
      const bool warn = hold > 0 && imbalance_max > imbalance_warn;
      ctx.set_result("inertia_warning", warn ? 1.0 : 0.0);
      char msg[512];
      if (warn) {
        std::snprintf(msg, sizeof msg,
                      "loading: warning: the top and bottom platen forces differed by %.3g of the load in the hold "
                      "(> imbalance_warn %.3g): the mass-scaled specimen's inertia is not negligible and its curve "
                      "may be 1%% or more off the quasi-static one (kinetic/stored energy %.3g); use a smaller dt "
                      "or dt_growth, or integrator: quasi_static",
                      imbalance_max, imbalance_warn, ratio_max);
        ctx.log(msg);
      } else if (n_ratio > 0 && ratio_max > energy_warn) {
        std::snprintf(msg, sizeof msg,
                      "loading: note: kinetic/stored energy reached %.3g in the hold (> energy_ratio_warn %.3g); "
                      "the platen forces stayed within %.3g of each other (imbalance_warn %.3g), so this is taken "
                      "as the steady creep drift of mass-scaled particles, not inertia",
                      ratio_max, energy_warn, imbalance_max, imbalance_warn);
        ctx.log(msg);
      }
    }
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(Loading)
