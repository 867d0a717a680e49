// Model criticism on the DEM itself (pipelines/discrepancy.yaml): the loop that `creepdem diagnose` starts,
// carried through to a new DEM run.
//
//  1. base: the base pipeline simulates every measured curve at its conditions (temperature, load, hold,
//     recovery: overrides of settings.temperature_c and of the stage named `loading`);
//  2. diagnosis of the measured against the base curves (diagnose.hpp): the cause;
//  3. the extension that cause calls for, calibrated by DEM runs on the curves named in `calibrate_on` only:
//     micro_macro_scaling: a conversion_calibration stage, its factor by secant steps on the strain scale;
//     stress_nonlinearity: burgers_powerlaw in the mortar contacts, its exponent by secant steps on the log
//     ratio of the compliances at the highest and lowest calibration loads (pipelines/discrepancy_stress.yaml);
//     tertiary_damage: burgers_damage, its damage rate on the late compliance, a run that ruptures the
//     specimen bracketing it from above (pipelines/discrepancy_damage.yaml);
//     retardation_spectrum and viscoplastic_flow: not yet (the diagnosis's macro model is reported);
//  4. a new DEM run of the extended pipeline on the curves held out;
//  5. the gain: 1 - RMSE(extended DEM, held out) / RMSE(base DEM, held out), with the macro model's gain of
//     the diagnosis beside it.
// The run folder holds summary.json, curves.csv (every measured curve with its base and extended DEM
// prediction), diagnosis/ (diagnosis.json, report.html), extended.yaml (the calibrated pipeline, to rerun),
// base/ and extended/ (one run folder per curve) and the report.
#pragma once
#include <creepdem/curves.hpp>
#include <creepdem/pipeline.hpp>
#include <creepdem/runner.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace creepdem {

// The test a measured curve records: load (its largest stress), how long it was held at load after the ramp,
// and how long it was followed at (near) zero stress. `file` names the curve's source in errors.
struct CurveConditions {
  double temperature_c = 0, stress_mpa = 0, ramp_s = 0, hold_s = 0, recovery_s = 0;
};
CurveConditions conditions_of(const Curve& c, const std::string& file);

// The overrides that make a pipeline (its stage named `loading`) run the test of curve c, read as `k`.
Overrides conditions_overrides(const Curve& c, const CurveConditions& k);

// Runs `pipeline` once per measured curve in `which` (indices), each into out_dir/NNN (NNN: index + 1), with
// `extra` overrides first; returns the simulated curves, named as the measured ones, in the order of `which`.
std::vector<Curve> simulate_measured(const std::vector<Curve>& measured, const std::string& measured_file,
                                     const std::vector<size_t>& which, const std::filesystem::path& pipeline,
                                     const PluginRegistry& registry, const Overrides& extra,
                                     const std::filesystem::path& out_dir, const RunOptions& options);

// The strain of `simulated` at each time of `measured` (linear interpolation; held at the ends).
std::vector<double> strain_at(const Curve& simulated, const std::vector<double>& times);

// Runs the loop of a pipeline with a `discrepancy:` section into out_dir.
void run_discrepancy(const Pipeline& p, const PluginRegistry& registry, const RunOptions& options,
                     const std::filesystem::path& out_dir);

}  // namespace creepdem
