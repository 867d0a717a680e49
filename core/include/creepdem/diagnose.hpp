// `creepdem diagnose`: model criticism. Given measured creep curves and what a creepdem run predicted for
// the same curves, say what the simulation gets wrong, name the cause, fit the extended model that cause
// calls for and measure its gain on held-out curves.
//
// The diagnosis works at the mixture level on the curves (a DEM run of Burger's contacts is, to a good
// approximation, a Burger's body at the mixture level). It fits one extended macro model per cause to the
// measured curves (weighted least squares under a noise model estimated from the curves' high-frequency
// content), compares them with the Bayesian information criterion and converts the differences to scores
// (BIC weights). An effect is only named when it explains a material part of the misfit: at least
// `materiality` of the noise variance per sample; otherwise the simulation agrees within its noise (`none`).
// Held-out error: the extended model is refitted without the curves at one stress level (the interior levels
// of each temperature group: interpolation, which a macro model should do; with two levels each in turn;
// with one level, each replicate curve in turn) and predicts them; gain = 1 - RMSE_extended / RMSE_simulation
// on those held-out curves.
#pragma once
#include <creepdem/curves.hpp>
#include <creepdem/diagnose_data.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace creepdem {

struct DiagnoseOptions {
  double materiality = 0.25;        // explained variance per sample, in noise variances, to name an effect
  std::string gnuplot = "gnuplot";  // command for the report's figures; empty: no figures (the HTML says so)
};

struct DiagnosisParameter {
  std::string name, unit, meaning, group;  // group: "all curves" or "T = 40 C"
  double value = 0, std_error = 0;         // std_error NaN: not determined by the data
};

struct DiagnosisCandidate {
  std::string cause, model, description;
  size_t parameters = 0;
  double chi2 = 0, bic = 0, delta_bic = 0, score = 0;  // score: BIC weight (sums to 1 over the candidates)
  double explained = 0;       // (chi2_simulation - chi2) / samples: misfit explained, in noise variances
  double rmse_fit = 0;        // on all curves, strain
  double rmse_heldout = 0;    // pooled over the held-out folds (NaN: no fold)
  std::vector<DiagnosisParameter> fitted;
};

struct DiagnosisStatistic {
  std::string key;
  double value = 0;
  std::string meaning;
};

struct DiagnosisCurve {
  std::string name;
  double temperature_c = 0, load_mpa = 0;
  bool heldout = false;
  std::vector<double> t, stress, measured, simulated, extended;
};

struct Diagnosis {
  std::string cause;
  double confidence = 0;
  std::vector<std::string> evidence;             // the decisive statistics, in words and numbers
  bool signature_seen = false;                   // the chosen cause's own residual statistic shows it too
  std::vector<DiagnosisStatistic> statistics;     // every residual statistic
  std::vector<DiagnosisCandidate> candidates;     // one per cause, in the fixed order
  struct {
    double rmse = 0, rmse_relative = 0, rmse_over_noise = 0, rmse_heldout = 0;
  } base;
  struct {
    std::string cause, model, description, fitted_on, heldout_on;
    std::vector<DiagnosisParameter> parameters;
    double rmse_fit = 0, rmse_heldout = 0;
  } extended;
  std::optional<double> gain;  // empty for `none` (and when no curve can be held out)
  std::string gain_note;
  diagnose::NoiseModel noise;
  size_t samples = 0;
  std::string measured_label, simulated_label;
  std::vector<DiagnosisCurve> curves;
};

// The diagnosis of measured against simulated curves (both in the curve format, same names). The labels
// name the two sources in messages. Throws Error for inconsistent input.
Diagnosis diagnose_curves(const std::vector<Curve>& measured, const std::vector<Curve>& simulated,
                          const DiagnoseOptions& options = {}, const std::string& measured_label = "measured",
                          const std::string& simulated_label = "simulated");

// Reads both files (errors name file and line) and diagnoses them.
Diagnosis diagnose_files(const std::filesystem::path& measured, const std::filesystem::path& simulated,
                         const DiagnoseOptions& options = {});

// diagnosis.json and report.html (with gnuplot figures under figures/) in out_dir (created if needed).
void write_diagnosis(const Diagnosis& d, const std::filesystem::path& out_dir, const DiagnoseOptions& options = {});
std::string diagnosis_json(const Diagnosis& d);

}  // namespace creepdem
