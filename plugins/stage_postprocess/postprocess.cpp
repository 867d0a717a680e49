// Stage `postprocess`: creep strain and compliance, creep stages and rates, and a Burger's fit of the
// simulated creep curve (the blackboard "creep_curve" of the loading stage).
//
// Definitions (t_r = ramp time, T = hold time; the hold is [t_r, t_r + T] after loading began):
//   fit time       the ramp is replaced by a step at t_r / 2 (Boltzmann: exact for the linear part, error of
//                  order (t_r/tau)^2 in the rest), so the fit uses t' = t - t_r/2 over the hold samples.
//   Burger's fit   eps(t') = sigma [1/E1 + t'/eta1 + (1 - exp(-E2 t'/eta2))/E2] by least squares
//                  (burgers_fit.hpp) with sigma the target stress: mixture-level E1, E2, eta1, eta2 and R^2.
//   initial creep rate       slope of a straight-line fit over the first `initial_window` seconds of the hold
//                            (creep_rate_initial_per_s), and the fitted curve's slope at the step,
//                            sigma (1/eta1 + 1/eta2) (creep_rate_initial_fit_per_s).
//   isokinetic creep rate    slope of a straight-line fit over the last third of the hold
//                            (creep_rate_isokinetic_per_s); the fit's sigma/eta1 (..._fit_per_s).
//   creep stages   deceleration (primary) from loading until the fitted rate has fallen to (1 + stage_tolerance)
//                  x its isokinetic value sigma/eta1, isokinetic (secondary) after that:
//                  t_iso = t_r/2 + tau ln(sigma/E2 / (tau sigma/eta1 stage_tolerance)) (hold end if not reached,
//                  with isokinetic_stage_reached = 0). The accelerated (tertiary) stage is not modelled (no damage),
//                  as in the paper's simulations.
//   compliance     J(t) = eps(t) / sigma in 1/MPa (sigma the target stress; after a seated start, loading's
//                  release_time, eps + the seating's strain), written with the strain and the fit
//                  to `compliance_file` in the run folder (curves.csv rows have no compliance column).
//   recovery       with a recovery period: recovered fraction = (eps_end_hold - eps_end) / eps_end_hold.
// The paper's numbers (0.6 MPa, 40 C): initial ~3.67e-6 1/s, isokinetic ~1.37e-7 1/s.
#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "burgers_fit.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;

struct Postprocess {
  static constexpr const char* name = "postprocess";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "creep compliance, creep stages and rates, Burger's fit of the creep curve";
  static constexpr const char* reads = "creep_curve";
  static constexpr const char* writes = "creep_summary";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("initial_window", "s", 60.0, 1e-9, 1e9, "window of the initial creep rate"),
      creepdem::number_param("stage_tolerance", "1", 0.1, 1e-6, 10.0,
                             "isokinetic stage: fitted rate within this fraction of sigma/eta1"),
      creepdem::text_param("compliance_file", "compliance.csv", "file in the run folder (empty: none)"),
  };

  static void run(StageContext& ctx) {
    const auto t = ctx.array("creep_time_s"), eps = ctx.array("creep_strain");
    const auto sched = ctx.array("creep_schedule");
    if (t.size() != eps.size() || sched.size() < 9) throw StageError("postprocess: malformed 'creep_curve' arrays");
    const double sigma = sched[0], t_r = sched[1], hold = sched[2], recovery = sched[4];
    // A seated start (loading's release_time) zeroes the strain under the seating stress. The material's
    // compliance needs the whole strain, so the fit and the compliance add back the seating's (seating_strain,
    // from the packed height) and treat the load as one step at t_r / 2, as they treat the ramp: the seating
    // went on release_time + t_r / 2 earlier, an error of order seating / stress x that time / tau (on
    // test_stage_loading's block, seated at 20% for 10 s, the fit is within 0.5% of the unseated run's).
    const bool seated = sched.size() > 10 && sched[9] > 0;
    const double seating_strain = seated ? sched[10] : 0.0;
    if (seated) {
      char msg[200];
      std::snprintf(msg, sizeof msg,
                    "postprocess: seated start at %.4g MPa: fit and compliance add back its strain %.4g",
                    sched[9] * 1e-6, seating_strain);
      ctx.log(msg);
    }
    const double t_end = t_r + hold;
    const double sigma_mpa = sigma * 1e-6;

    // Hold samples, fit time from the equivalent step at t_r / 2.
    std::vector<double> th, eh, tfit;
    for (size_t k = 0; k < t.size(); ++k)
      if (t[k] >= t_r - 1e-9 && t[k] <= t_end + 1e-9) th.push_back(t[k]), eh.push_back(eps[k]);
    if (th.size() < 5) throw StageError("postprocess: fewer than 5 samples in the hold; lower output_interval");
    for (double x : th) tfit.push_back(x - 0.5 * t_r);
    std::vector<double> eh_whole = eh;  // from the packed height
    for (double& e : eh_whole) e += seating_strain;
    const double span = tfit.back();
    const auto fit = creepdem::fit::burgers(tfit, eh_whole, std::max(span * 1e-4, 1e-9), span * 1e3);
    if (!fit.ok) throw StageError("postprocess: the Burger's fit failed");

    const auto initial = creepdem::fit::line(th, eh, t_r, t_r + ctx.number("initial_window"));
    const auto iso = creepdem::fit::line(th, eh, t_end - hold / 3.0, t_end);
    const double tol = ctx.number("stage_tolerance");
    double t_iso = t_end;
    bool reached = false;
    if (fit.b > 0 && fit.c > 0) {
      const double x = fit.c / (fit.tau * fit.b * tol);
      const double ti = 0.5 * t_r + (x > 1 ? fit.tau * std::log(x) : 0.0);
      if (ti <= t_end) t_iso = std::max(ti, t_r), reached = true;
    }
    double eps_iso = eh.back();
    for (size_t k = 0; k < th.size(); ++k)
      if (th[k] >= t_iso) {
        eps_iso = eh[k];
        break;
      }

    ctx.set_result("creep_strain_end_of_hold", eh.back());
    ctx.set_result("creep_compliance_end_of_hold_per_mpa", eh_whole.back() / sigma_mpa);
    ctx.set_result("creep_rate_initial_per_s", initial.n >= 2 ? initial.slope : fit.rate(0.5 * t_r));
    ctx.set_result("creep_rate_initial_samples", double(initial.n));
    ctx.set_result("creep_rate_initial_fit_per_s", fit.rate(0.0));
    ctx.set_result("creep_rate_isokinetic_per_s", iso.slope);
    ctx.set_result("creep_rate_isokinetic_fit_per_s", fit.b);
    ctx.set_result("creep_stage_deceleration_end_s", t_iso);
    ctx.set_result("creep_stage_deceleration_end_strain", eps_iso);
    ctx.set_result("isokinetic_stage_reached", reached ? 1.0 : 0.0);
    ctx.set_result("burgers_fit_E1_pa", fit.E1(sigma));
    ctx.set_result("burgers_fit_E2_pa", fit.E2(sigma));
    ctx.set_result("burgers_fit_eta1_pa_s", fit.eta1(sigma));
    ctx.set_result("burgers_fit_eta2_pa_s", fit.eta2(sigma));
    ctx.set_result("burgers_fit_retardation_time_s", fit.tau);
    ctx.set_result("burgers_fit_r2", fit.r2);
    if (recovery > 0) {
      const double recovered = eh.back() > 0 ? (eh.back() - eps.back()) / eh.back() : 0.0;
      ctx.set_result("creep_recovered_fraction", recovered);
      ctx.set_result("creep_strain_end_of_recovery", eps.back());
    }
    ctx.set_array("creep_summary", {fit.E1(sigma), fit.E2(sigma), fit.eta1(sigma), fit.eta2(sigma), fit.r2,
                                    initial.slope, iso.slope, t_iso});

    const std::string file = ctx.text("compliance_file");
    if (!file.empty()) {
      const std::filesystem::path path = std::filesystem::path(ctx.api->output_dir(ctx.h)) / file;
      std::ofstream out(path);
      if (!out) {
        ctx.log("postprocess: warning: cannot write " + path.string());
        return;
      }
      out << "time_s,strain,compliance_per_mpa,burgers_fit_strain\n";
      char line[160];
      for (size_t k = 0; k < t.size(); ++k) {
        const double tf = t[k] - 0.5 * t_r;
        const bool in_hold = t[k] >= t_r - 1e-9 && t[k] <= t_end + 1e-9;
        std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,", t[k], eps[k], (eps[k] + seating_strain) / sigma_mpa);
        out << line;
        if (in_hold) std::snprintf(line, sizeof line, "%.9g", fit.strain(tf) - seating_strain), out << line;
        out << '\n';
      }
    }
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(Postprocess)
