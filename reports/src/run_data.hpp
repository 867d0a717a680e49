// A run folder in memory: its studies, each with its sweep members, their summaries and curves.
#pragma once
#include <creepdem/json_file.hpp>  // read_json_file
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace creepdem::report {

using Json = nlohmann::json;

// One curve of curves.csv: the five required columns plus any extra ones, all by header name.
struct Curve {
  std::string name;
  std::map<std::string, std::vector<double>> columns;  // time_s, stress_mpa, temperature_c, strain, ...
  size_t size() const;
  const std::vector<double>& at(const std::string& column) const;  // throws if absent
};

// One simulation: a single run, or one member of a sweep.
struct Member {
  std::string label;                                        // folder name ("" for a single run)
  std::vector<std::pair<std::string, std::string>> overrides;  // sweep values, as written
  std::filesystem::path folder;
  Json summary;                                             // that run's summary.json
  std::vector<Curve> curves;                                // curve names without the member prefix
  double result(const std::string& key) const;              // summary.results[key]; NaN when absent or null
  bool has_result(const std::string& key) const;
};

// One study: a pipeline run once or as a sweep.
struct Study {
  std::string name;                  // pipeline name
  std::string slug;                  // file-name safe, unique in the report (the page is <slug>.html)
  std::filesystem::path folder;      // the study's run folder
  std::string rel_folder;            // that folder relative to the run folder ("" for the run folder itself)
  bool sweep = false;
  std::vector<Member> members;
  std::vector<std::pair<std::string, std::vector<std::string>>> sweep_axes;  // from resolved.yaml
  YAML::Node resolved;               // resolved.yaml
  std::string resolved_text;
  double wall_s = 0;                 // the whole study (all members)
};

struct Run {
  std::filesystem::path dir;
  bool of_studies = false;           // a pipeline of pipelines (paper.yaml)
  std::string name;
  std::vector<Study> studies;
  YAML::Node resolved;               // the top resolved.yaml (for a single run or sweep: the study's)
  double wall_s = 0;
};

// Reads everything the report needs; throws creepdem::Error naming the file for bad input.
Run read_run(const std::filesystem::path& dir);

// Reads a curve file (curve,time_s,stress_mpa,temperature_c,strain[,extra]); throws Error naming file:line.
std::vector<Curve> read_curve_file(const std::filesystem::path& file);

}  // namespace creepdem::report
