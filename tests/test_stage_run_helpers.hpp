// Shared by the stage tests of contact_assignment, weibull, conversion_calibration, loading and postprocess:
// run a stage plugin by name with SI parameters, read a numeric result back, compare contact parameters.
#pragma once
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/stage_host.hpp>

#include <filesystem>
#include <string>
#include <variant>
#include <vector>

namespace test_stage {

inline const creepdem::PluginRegistry& registry() {
  static const creepdem::PluginRegistry reg(std::vector<std::filesystem::path>{CREEPDEM_PLUGIN_DIR});
  return reg;
}

inline std::filesystem::path out_dir(const std::string& name) {
  const auto dir = std::filesystem::path(CREEPDEM_BINARY_DIR) / "test_out" / name;
  std::filesystem::create_directories(dir);
  return dir;
}

inline creepdem::ParamValue num(double v) { return {v, std::nullopt}; }
inline creepdem::ParamValue txt(const std::string& s) { return {std::nullopt, s}; }

inline void run(creepdem::StageHost& host, const std::string& stage, const creepdem::ParamMap& params = {}) {
  const auto& p = registry().get(stage, CREEPDEM_KIND_STAGE);
  host.run_stage(p, creepdem::resolve_params(p.info(), params, "test " + stage), "test " + stage);
}

// A numeric result; throws when absent so a missing key fails the test loudly.
inline double result(const creepdem::StageHost& host, const std::string& key) {
  for (const auto& [k, v] : host.results)
    if (k == key) {
      if (const double* d = std::get_if<double>(&v)) return *d;
      throw creepdem::Error("result '" + key + "' is text");
    }
  throw creepdem::Error("no result '" + key + "'");
}

inline std::string text_result(const creepdem::StageHost& host, const std::string& key) {
  for (const auto& [k, v] : host.results)
    if (k == key) {
      if (const std::string* s = std::get_if<std::string>(&v)) return *s;
    }
  throw creepdem::Error("no text result '" + key + "'");
}

// Parameter `name` of each active particle contact between phases a and b over its model's nominal value (set
// 0): the factor a stage applied to it.
inline std::vector<double> contact_ratios(const creepdem::World& W, const char* name, int a, int b) {
  std::vector<double> out;
  for (size_t k = 0; k < W.pairs.size(); ++k) {
    if (!(W.pairs.flags[k] & creepdem::kActive) || W.pairs.j[k] < 0) continue;
    const int pa = W.particles.phase[W.pairs.i[k]], pb = W.particles.phase[W.pairs.j[k]];
    if (!((pa == a && pb == b) || (pa == b && pb == a))) continue;
    const auto& m = W.models.at(W.pairs.model[k]);
    const int idx = creepdem::param_index(*m.info, name);
    out.push_back(m.params(W.pairs.param_set[k])[idx] / m.params(0)[idx]);
  }
  return out;
}

}  // namespace test_stage
