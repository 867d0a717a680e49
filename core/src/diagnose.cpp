// The diagnosis: fit every cause's extended model, compare them, cross-validate, state the evidence.
#include <creepdem/diagnose.hpp>
#include <creepdem/diagnose_fit.hpp>
#include <creepdem/diagnose_models.hpp>
#include <creepdem/diagnose_stats.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace creepdem {
namespace {

using namespace diagnose;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double bic(double chi2, size_t n, size_t k) {
  return double(n) * std::log(chi2 / double(n)) + double(k) * std::log(double(n));
}

struct Fold {
  std::vector<char> heldout;
  std::string label;
};

// Held-out folds (see diagnose.hpp): per temperature group, the interior stress levels; with two levels
// each; with one level and replicates, each curve.
std::vector<Fold> make_folds(const FitData& d) {
  std::vector<Fold> folds;
  for (size_t g = 0; g < d.groups(); ++g) {
    std::vector<double> levels;
    std::vector<size_t> members;
    for (size_t k = 0; k < d.curves.size(); ++k) {
      if (d.curves[k].group != int(g)) continue;
      members.push_back(k);
      const double s = d.curves[k].load_mpa;
      if (std::none_of(levels.begin(), levels.end(), [&](double l) { return std::abs(l - s) <= 0.02 * s; }))
        levels.push_back(s);
    }
    std::sort(levels.begin(), levels.end());
    std::vector<double> held;
    if (levels.size() >= 3) held.assign(levels.begin() + 1, levels.end() - 1);
    else if (levels.size() == 2) held = levels;
    const std::string where = d.groups() > 1 ? fmt::format(" at {} C", d.group_temperature_c[g]) : "";
    for (double l : held) {
      Fold f{std::vector<char>(d.curves.size(), 0), fmt::format("{} MPa{}", l, where)};
      for (size_t k : members)
        if (std::abs(d.curves[k].load_mpa - l) <= 0.02 * l) f.heldout[k] = 1;
      folds.push_back(std::move(f));
    }
    if (levels.size() == 1 && members.size() >= 2)
      for (size_t k : members) {
        Fold f{std::vector<char>(d.curves.size(), 0), fmt::format("curve {}", d.curves[k].name)};
        f.heldout[k] = 1;
        folds.push_back(std::move(f));
      }
  }
  return folds;
}

std::string group_label(const FitData& d, int g) {
  return g < 0 ? "all curves" : fmt::format("T = {} C", d.group_temperature_c[size_t(g)]);
}

std::vector<DiagnosisParameter> describe_parameters(const MacroModel& m, const FitData& d, const FitResult& f) {
  std::vector<DiagnosisParameter> out;
  size_t j = 0;
  for (const auto& p : m.shared_params()) out.push_back({p.name, p.unit, p.meaning, group_label(d, -1), f.value[j], f.std_error[j]}), ++j;
  for (size_t g = 0; g < d.groups(); ++g)
    for (const auto& p : m.group_params())
      out.push_back({p.name, p.unit, p.meaning, group_label(d, int(g)), f.value[j], f.std_error[j]}), ++j;
  return out;
}

// The raw simulation's misfit (scatter included): the base error the diagnosis reports.
Misfit raw_misfit(const FitData& d, const std::vector<char>& use) {
  Misfit f;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    if (!use[k]) continue;
    const FitCurve& c = d.curves[k];
    for (size_t i = 0; i < c.size(); ++i) {
      const double e = c.simulated_raw[i] - c.measured[i];
      f.chi2 += c.weight[i] * e * e, f.sse += e * e;
    }
    f.points += c.size();
  }
  return f;
}

struct Evaluated {
  FitResult fit;
  double bic = 0, heldout_sse = 0;
  size_t heldout_points = 0;
};

void add_stat(Diagnosis& r, const std::string& key, double v, const std::string& meaning) {
  r.statistics.push_back({key, v, meaning});
}

void record_statistics(Diagnosis& r, const Statistics& s) {
  add_stat(r, "noise_rel", r.noise.rel, "relative noise of a measured sample (second differences)");
  add_stat(r, "noise_abs", r.noise.abs, "absolute noise of a measured sample, strain");
  add_stat(r, "base_rms_over_noise", s.base_rms_over_noise, "simulation misfit / measurement noise (1: within noise)");
  add_stat(r, "scale_factor", s.scale_factor, "best single factor measured/simulated");
  add_stat(r, "scale_factor_se", s.scale_factor_se, "its standard error");
  add_stat(r, "scaled_rms_over_noise", s.scaled_rms_over_noise, "misfit after that factor / noise");
  add_stat(r, "curve_factor_chi2", s.curve_factor_chi2, "scatter of per-curve factors, reduced chi-square (1: one factor)");
  add_stat(r, "spectrum_delta_bic", s.spectrum_delta_bic, "BIC(1 Kelvin) - BIC(2 Kelvin), linear fits to all curves");
  add_stat(r, "stress_exponent", s.stress_exponent, "d ln J / d ln stress at the end of loading, measured (0: linear)");
  add_stat(r, "stress_exponent_se", s.stress_exponent_se, "its standard error");
  add_stat(r, "stress_exponent_simulated", s.stress_exponent_simulated, "the same on the simulated curves");
  add_stat(r, "late_acceleration_z", s.late_acceleration_z,
           "z of (creep rate in the last fifth of loading - smallest earlier rate) (> 0: accelerating)");
  add_stat(r, "late_rate_ratio", s.late_rate_ratio, "creep rate in the last fifth / the smallest earlier rate");
  add_stat(r, "recovery_excess", s.recovery_excess, "strain left after unloading beyond linear viscoelasticity");
  add_stat(r, "recovery_excess_rel", s.recovery_excess_rel, "that excess / the linear viscoelastic prediction");
  add_stat(r, "recovery_excess_z", s.recovery_excess_z, "that excess in noise units of its mean");
}

// Whether the residual statistic of `cause` shows its signature on its own (a 3-sigma or BIC-10 level).
bool signature_seen(const std::string& cause, const Statistics& s) {
  if (cause == "none") return s.base_rms_over_noise < 1.5;
  if (cause == "micro_macro_scaling") return s.scaled_rms_over_noise < 0.5 * s.base_rms_over_noise;
  if (cause == "retardation_spectrum") return s.spectrum_delta_bic > 10;
  if (cause == "stress_nonlinearity")
    return s.several_stresses && std::abs(s.stress_exponent - s.stress_exponent_simulated) > 3 * s.stress_exponent_se;
  if (cause == "tertiary_damage") return s.late_acceleration_z > 3;
  return s.has_recovery && s.recovery_excess_z > 3;
}

// The sentence that states the chosen cause's signature in the curves.
std::string signature(const std::string& cause, const Statistics& s, const Diagnosis& r, double materiality) {
  if (cause == "none")
    return fmt::format("the simulation misses the measurement by {:.2f} x the noise, and no extended model explains "
                       "{:.2f} noise variances per sample or more (best: {:.3f})",
                       s.base_rms_over_noise, materiality,
                       std::max_element(r.candidates.begin(), r.candidates.end(),
                                        [](auto& a, auto& b) { return a.explained < b.explained; })
                           ->explained);
  if (cause == "micro_macro_scaling")
    return fmt::format("one factor measured/simulated = {:.4f} +- {:.4f} fits every curve: the misfit falls from {:.2f} "
                       "to {:.2f} x the noise; per-curve factors scatter with reduced chi-square {:.2f}",
                       s.scale_factor, s.scale_factor_se, s.base_rms_over_noise, s.scaled_rms_over_noise,
                       s.curve_factor_chi2);
  if (cause == "retardation_spectrum")
    return fmt::format("two Kelvin elements beat one by BIC {:.1f} in linear viscoelastic fits to all curves; the "
                       "compliance does not depend on the stress (d ln J / d ln stress = {:.3f} +- {:.3f})",
                       s.spectrum_delta_bic, s.stress_exponent, s.stress_exponent_se);
  if (cause == "stress_nonlinearity")
    return fmt::format("the compliance at the end of loading depends on the stress: d ln J / d ln stress = {:.3f} +- "
                       "{:.3f} measured against {:.3f} simulated",
                       s.stress_exponent, s.stress_exponent_se, s.stress_exponent_simulated);
  if (cause == "tertiary_damage")
    return fmt::format("the creep rate accelerates late in loading: in curve '{1}' the last fifth of the loading "
                       "creeps x {2:.2f} faster than the slowest earlier fifth (z = {0:.1f})",
                       s.late_acceleration_z, s.late_acceleration_curve, s.late_rate_ratio);
  return fmt::format("after unloading {:.3g} strain ({:.0f}% of the linear viscoelastic prediction, z = {:.1f}) more is "
                     "left than the Boltzmann superposition of a linear viscoelastic model fitted to the loading "
                     "phases predicts",
                     s.recovery_excess, 100 * s.recovery_excess_rel, s.recovery_excess_z);
}

}  // namespace

Diagnosis diagnose_curves(const std::vector<Curve>& measured, const std::vector<Curve>& simulated,
                          const DiagnoseOptions& options, const std::string& measured_label,
                          const std::string& simulated_label) {
  const FitData d = prepare_data(measured, simulated, measured_label, simulated_label);
  const size_t n = d.points(), K = kCauses.size();
  const auto models = make_candidate_models();
  const std::vector<char> all(d.curves.size(), 1);

  // Every candidate on all curves.
  FitResult burgers;
  const StartInfo info = start_info(d, all, &burgers);
  std::vector<Evaluated> ev(K);
  for (size_t k = 0; k < K; ++k) {
    ev[k].fit = fit_model(*models[k], d, all, models[k]->starts(d, info));
    ev[k].bic = bic(ev[k].fit.chi2, n, models[k]->parameter_count(d.groups()));
  }
  // Held-out folds: refit without the held-out curves, predict them.
  const auto folds = make_folds(d);
  double base_sse = 0;
  size_t held_points = 0;
  for (const auto& f : folds) {
    std::vector<char> train(d.curves.size());
    for (size_t k = 0; k < train.size(); ++k) train[k] = !f.heldout[k];
    const StartInfo fi = start_info(d, train);
    for (size_t k = 0; k < K; ++k) {
      const FitResult fr = fit_model(*models[k], d, train, models[k]->starts(d, fi));
      const Misfit m = misfit(*models[k], d, fr.value, f.heldout);
      ev[k].heldout_sse += m.sse, ev[k].heldout_points += m.points;
    }
    const Misfit b = raw_misfit(d, f.heldout);
    base_sse += b.sse, held_points += b.points;
  }

  Diagnosis r;
  r.noise = d.noise, r.samples = n;
  r.measured_label = measured_label, r.simulated_label = simulated_label;
  // A cause whose defining evidence the data cannot hold is not a candidate: strain left after unloading
  // (viscoplastic_flow) needs a curve with a recovery. Without one, a hardening viscoplastic element is just
  // one more stress-dependent creep term, and it won (seen: DEM curves with Norton dashpots, no recovery,
  // named viscoplastic_flow over stress_nonlinearity by BIC 16). It is still fitted and listed.
  const bool any_recovery =
      std::any_of(d.curves.begin(), d.curves.end(), [](const auto& c) { return c.has_recovery(); });
  const auto identifiable = [&](size_t k) { return any_recovery || kCauses[k] != std::string("viscoplastic_flow"); };
  double bic_min = INFINITY, wsum = 0;
  for (size_t k = 0; k < K; ++k)
    if (identifiable(k)) bic_min = std::min(bic_min, ev[k].bic);
  for (size_t k = 0; k < K; ++k)
    if (identifiable(k)) wsum += std::exp(-0.5 * (ev[k].bic - bic_min));
  size_t best = 0;
  for (size_t k = 0; k < K; ++k) {
    DiagnosisCandidate c;
    c.cause = kCauses[k], c.model = models[k]->name(), c.description = models[k]->description();
    c.parameters = models[k]->parameter_count(d.groups());
    c.chi2 = ev[k].fit.chi2, c.bic = ev[k].bic, c.delta_bic = ev[k].bic - bic_min;
    c.score = identifiable(k) ? std::exp(-0.5 * c.delta_bic) / wsum : 0.0;
    c.explained = (ev[0].fit.chi2 - ev[k].fit.chi2) / double(n);
    c.rmse_fit = misfit(*models[k], d, ev[k].fit.value, all).rmse();
    c.rmse_heldout = ev[k].heldout_points ? std::sqrt(ev[k].heldout_sse / double(ev[k].heldout_points)) : kNaN;
    c.fitted = describe_parameters(*models[k], d, ev[k].fit);
    if (identifiable(k) && ev[k].bic < ev[best].bic) best = k;
    if (!identifiable(k))
      c.description += " [not a candidate here: no curve has a recovery, so strain left after unloading cannot be seen]";
    r.candidates.push_back(std::move(c));
  }
  // Materiality: a statistically clear but tiny effect is still an agreement within the noise.
  size_t chosen = best;
  const bool immaterial = best != 0 && r.candidates[best].explained < options.materiality;
  if (immaterial) chosen = 0;
  r.cause = kCauses[chosen];
  r.confidence = immaterial ? 1 - r.candidates[best].explained / options.materiality : r.candidates[best].score;

  // Base error of the simulation.
  const Misfit base = raw_misfit(d, all);
  double ss = 0;
  for (const auto& c : d.curves)
    for (double e : c.measured) ss += e * e;
  r.base.rmse = base.rmse();
  r.base.rmse_relative = r.base.rmse / std::sqrt(ss / double(n));
  r.base.rmse_over_noise = std::sqrt(base.chi2 / double(n));
  r.base.rmse_heldout = held_points ? std::sqrt(base_sse / double(held_points)) : kNaN;

  // The extended model of the chosen cause.
  const MacroModel& M = *models[chosen];
  r.extended.cause = r.cause, r.extended.model = M.name(), r.extended.description = M.description();
  r.extended.parameters = r.candidates[chosen].fitted;
  r.extended.rmse_fit = r.candidates[chosen].rmse_fit;
  r.extended.rmse_heldout = r.candidates[chosen].rmse_heldout;
  r.extended.fitted_on = fmt::format("all {} curves ({} samples)", d.curves.size(), n);
  std::string held;
  for (const auto& f : folds) held += (held.empty() ? "" : "; ") + f.label;
  r.extended.heldout_on = folds.empty() ? "none (no curve can be held out: each temperature has a single curve)"
                                        : fmt::format("each in turn, refitted without it: {}", held);
  if (chosen == 0) {
    r.gain_note = "no gain is claimed: the simulation agrees with the measurement within its noise, so there is "
                  "nothing for an extended model to recover";
  } else if (folds.empty()) {
    r.gain_note = "no gain can be measured: no curve can be held out";
  } else {
    r.gain = 1 - r.extended.rmse_heldout / r.base.rmse_heldout;
    r.gain_note = fmt::format("1 - held-out RMSE of {} ({:.3g}) / of the simulation ({:.3g})", M.name(),
                              r.extended.rmse_heldout, r.base.rmse_heldout);
  }

  // Evidence.
  const Statistics s = describe(d, burgers, ev[2].fit);
  record_statistics(r, s);
  add_stat(r, "simulated_noise_rel", d.simulated_noise.rel, "relative scatter of the simulated curves");
  add_stat(r, "simulated_smoothed", d.simulated_smoothed ? 1 : 0,
           "1: the simulation was compared through its trend (its scatter is material)");
  add_stat(r, "smoothing_rms_over_noise", d.smoothing_rms_over_noise,
           "RMS(simulated - trend) / the simulated scatter (about 1: the trend is right)");
  size_t runner = chosen == 0 ? 1 : 0;  // the best candidate other than the chosen one
  for (size_t k = 0; k < K; ++k)
    if (k != chosen && identifiable(k) && ev[k].bic < ev[runner].bic) runner = k;
  r.evidence.push_back(fmt::format("noise from second differences of {} samples: sd^2 = {:.3g}^2 + ({:.3g} strain)^2",
                                   d.noise.samples, d.noise.abs, d.noise.rel));
  r.evidence.push_back(fmt::format("the simulation misses the measurement by RMSE {:.4g} strain ({:.1f}% of the "
                                   "strain, {:.2f} x the noise)",
                                   r.base.rmse, 100 * r.base.rmse_relative, r.base.rmse_over_noise));
  if (immaterial)
    r.evidence.push_back(fmt::format("the BIC prefers {} but it explains only {:.3f} noise variances per sample "
                                     "(materiality threshold {:.2f})",
                                     kCauses[best], r.candidates[best].explained, options.materiality));
  else
    r.evidence.push_back(fmt::format("BIC over {} samples: {} ({}, {} parameters) beats {} by {:.1f} and explains "
                                     "{:.2f} noise variances per sample",
                                     n, r.cause, M.name(), r.candidates[chosen].parameters, kCauses[runner],
                                     r.candidates[runner].delta_bic - r.candidates[chosen].delta_bic,
                                     r.candidates[chosen].explained));
  r.signature_seen = signature_seen(r.cause, s);
  r.evidence.push_back(signature(r.cause, s, r, options.materiality) +
                       (r.signature_seen ? " (the signature of this cause)"
                                         : " (this statistic alone is not conclusive here: the decision rests on the "
                                           "model comparison)"));

  // Curves for the report.
  std::vector<std::vector<double>> pred;
  predict_all(M, d, ev[chosen].fit.value, pred);
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const FitCurve& c = d.curves[k];
    DiagnosisCurve dc{c.name, c.temperature_c, c.load_mpa, false, c.t, c.stress, c.measured, c.simulated_raw, pred[k]};
    for (const auto& f : folds) dc.heldout = dc.heldout || f.heldout[k];
    r.curves.push_back(std::move(dc));
  }
  return r;
}

Diagnosis diagnose_files(const std::filesystem::path& measured, const std::filesystem::path& simulated,
                         const DiagnoseOptions& options) {
  return diagnose_curves(read_curves(measured), read_curves(simulated), options, measured.string(), simulated.string());
}

}  // namespace creepdem
