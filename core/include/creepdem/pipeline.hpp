// Pipeline files: reading, overrides (--set, fidelity, sweeps), validation against the plugins' schemas and
// the chain check (every stage's inputs provided by an earlier stage). Nothing runs here: see runner.hpp.
//
// Format (YAML):
//   name: creep_validation
//   description: ...
//   settings: {seed: 1, temperature_c: 40, fidelity: default}
//                                     # also quasi_static_spin_tie: the quasi-static solver's tie on rotations
//                                     # (QuasiStaticOptions::spin_regularisation; for studies of its effect)
//   fidelity:                         # optional overrides per fidelity level, as key paths
//     quick: {stages.mortar_fill.diameter: 4 mm}
//   stages:
//     - plugin: gradation             # a stage plugin
//       name: gradation               # optional instance name (default: the plugin name), unique
//       params: {binder_ratio: 0.081, mortar_diameter: 1 mm}
//   sweep:                            # optional: one run per combination
//     stages.loading.stress: [0.4 MPa, 0.6 MPa, 0.8 MPa]
//   discrepancy:                      # instead of stages: model criticism on the DEM (discrepancy.hpp)
//     measured: ../datasets/discrepancy_measured.csv   # curve file, relative to this file
//     base: creep_validation.yaml                      # the DEM pipeline that simulates each curve
//     calibrate_on: [c04, c08]                         # curves the extension is calibrated on; others held out
// Quantities may carry units ("0.6 MPa", "3 h"); they are converted once into the unit the parameter declares.
#pragma once
#include <creepdem/plugin_loader.hpp>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace creepdem {

struct StageSpec {
  std::string name;    // instance name
  std::string plugin;  // plugin name
  int line = 0;        // 1-based line of the stage entry
  const LoadedPlugin* loaded = nullptr;
  ResolvedParams params;
  ParamMap given;      // as written (after overrides), for resolved.yaml
};

struct SweepAxis {
  std::string path;
  std::vector<std::string> values;  // as written
};

// The `discrepancy:` section (files resolved against the pipeline's folder).
struct DiscrepancySpec {
  bool present = false;
  std::filesystem::path measured, base;
  std::string measured_text, base_text;  // as written
  std::vector<std::string> calibrate_on;
  int iterations = 3;       // DEM calibration runs at most
  double tolerance = 0.01;  // stop calibrating when the strain scale left is within this of 1
};

struct Settings;

struct Pipeline {
  std::filesystem::path file;
  std::string name, description;
  uint64_t seed = 1;
  double temperature_c = 40.0;
  std::string fidelity = "default";
  std::optional<double> quasi_static_spin_tie;  // settings.quasi_static_spin_tie; unset: the solver's default
  std::vector<StageSpec> stages;
  std::vector<SweepAxis> sweep;
  std::vector<std::string> studies;  // a pipeline of pipelines (paper.yaml): other files, relative to this one
  DiscrepancySpec discrepancy;
  YAML::Node report;                 // free-form report settings (the paper's numbers to compare with)
  std::vector<std::pair<std::string, std::string>> overrides;  // all applied, in order
};

using Overrides = std::vector<std::pair<std::string, std::string>>;

// Parses "key.path=value" from the command line; throws Error naming the bad argument.
std::pair<std::string, std::string> parse_override(const std::string& arg);

// Reads, applies the fidelity section and `overrides` (in order), validates every stage against its plugin and
// checks the chain. Every error names the file, the line and the key. `sweep_member` overrides come last.
Pipeline load_pipeline(const std::filesystem::path& file, const PluginRegistry& registry,
                       const Overrides& overrides = {});

// All combinations of the sweep axes (empty when there is no sweep): each a list of overrides.
std::vector<Overrides> sweep_members(const Pipeline& p);
// A short folder name for one sweep member, e.g. "stress=0.4MPa_seed=2".
std::string member_label(const Overrides& member);

// The pipeline with every default filled in, as YAML text (resolved.yaml).
std::string resolved_yaml(const Pipeline& p);

// What decides the specimen after stages 0..last_stage: the global settings and those stages (plugin, version,
// every parameter), as YAML text. Two runs with the same key hold the same state after that stage (each stage
// draws from its own random stream), which is what lets a sweep share its preparation (RunOptions::specimen_cache).
std::string stage_prefix_key(const Pipeline& p, size_t last_stage);

}  // namespace creepdem
