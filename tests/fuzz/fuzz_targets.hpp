// What each fuzz harness checks for one input, shared by the libFuzzer harnesses (fuzz_*.cpp) and the
// regression test (tests/test_fuzz_regressions.cpp), so a saved finding is replayed by exactly the same code.
//
// The contract of a reader of user files: whatever the file holds, it returns a result or throws
// creepdem::Error. Each function below catches creepdem::Error and returns; anything else escapes, i.e. is a
// finding: another exception (e.g. a YAML::BadConversion), a crash or sanitizer report, or a
// fuzz::Finding for a returned result that breaks the reader's documented promises.
#pragma once
#include <creepdem/curves.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/pipeline.hpp>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace creepdem::fuzz {

struct Finding : std::logic_error {
  using std::logic_error::logic_error;
};

// One scratch file per process and purpose. In /dev/shm when there is one: the readers take a path, and a
// disk round trip per execution would halve the executions per second.
inline std::filesystem::path scratch_file(const std::string& stem, const std::string& ext) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
  if (const char* t = std::getenv("CREEPDEM_FUZZ_TMP")) dir = t;
  return dir / (stem + "_" + std::to_string(::getpid()) + ext);
}

// Writes `data` to `file` exactly (binary).
inline void write_exact(const std::filesystem::path& file, const uint8_t* data, size_t size) {
  std::FILE* f = std::fopen(file.c_str(), "wb");
  const bool ok = f && std::fwrite(data, 1, size, f) == size;
  if (f && std::fclose(f) != 0) throw std::runtime_error("fuzz: cannot close " + file.string());
  if (!ok) throw std::runtime_error("fuzz: cannot write " + file.string());
}

// ---- (a) the pipeline reader -----------------------------------------------------------------------------

// The stage fixtures (tests/stage_fixtures) and the real plugins, so inputs can reach every parameter check.
inline const PluginRegistry& fuzz_registry() {
  static const PluginRegistry r(std::vector<std::filesystem::path>{CREEPDEM_FIXTURE_DIR, CREEPDEM_PLUGIN_DIR});
  return r;
}

// Leading lines "#set key.path=value" (YAML comments, so the rest still parses) are overrides, as
// `creepdem run --set` would pass them: that puts apply_override under the fuzzer too.
inline std::vector<std::string> set_lines(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start < text.size() && text.compare(start, 5, "#set ") == 0) {
    const size_t end = text.find('\n', start);
    out.push_back(text.substr(start + 5, end == std::string::npos ? std::string::npos : end - start - 5));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

inline void check_pipeline_input(const uint8_t* data, size_t size) {
  static const std::filesystem::path file = scratch_file("creepdem_fuzz_pipeline", ".yaml");
  write_exact(file, data, size);
  try {
    Overrides overrides;
    for (const auto& line : set_lines(std::string(reinterpret_cast<const char*>(data), size)))
      overrides.push_back(parse_override(line));
    const Pipeline p = load_pipeline(file, fuzz_registry(), overrides);
    (void)resolved_yaml(p);
    // The sweep's members, as `creepdem validate` enumerates them; skipped when there are very many (a
    // resource question, not a reader bug, which would only make the fuzzer time out).
    double members = p.sweep.empty() ? 0 : 1;
    for (const auto& axis : p.sweep) members *= double(axis.values.size());
    if (members <= 256)
      for (const auto& m : sweep_members(p)) (void)member_label(m);
  } catch (const Error&) {
    // the documented way to refuse a file
  }
}

// ---- (b) the curve-CSV reader ------------------------------------------------------------------------------

// curves.hpp's promises for a file read_curves accepted.
inline void check_curve_promises(const std::vector<Curve>& curves) {
  if (curves.empty()) throw Finding("read_curves returned no curve without throwing");
  for (const auto& c : curves) {
    const size_t n = c.size();
    if (c.name.empty()) throw Finding("a curve with an empty name");
    if (c.stress_mpa.size() != n || c.temperature_c.size() != n || c.strain.size() != n || c.line.size() != n)
      throw Finding("curve '" + c.name + "': columns of different lengths");
    for (const auto& [key, v] : c.extra)
      if (v.size() != n) throw Finding("curve '" + c.name + "': extra column '" + key + "' has another length");
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(c.time_s[i]) || !std::isfinite(c.stress_mpa[i]) || !std::isfinite(c.temperature_c[i]) ||
          !std::isfinite(c.strain[i]))
        throw Finding("curve '" + c.name + "': a value that is not finite");
      if (i > 0 && !(c.time_s[i] > c.time_s[i - 1])) throw Finding("curve '" + c.name + "': times not increasing");
    }
  }
}

inline bool same_curve(const Curve& a, const Curve& b) {
  return a.name == b.name && a.time_s == b.time_s && a.stress_mpa == b.stress_mpa &&
         a.temperature_c == b.temperature_c && a.strain == b.strain && a.extra == b.extra;
}

// Reads the input; when accepted, checks the promises and that write_curves' output reads back as the same
// curves (the project's one exchange format: what it writes, it must read).
inline void check_curves_input(const uint8_t* data, size_t size) {
  static const std::filesystem::path file = scratch_file("creepdem_fuzz_curves", ".csv");
  static const std::filesystem::path rewritten = scratch_file("creepdem_fuzz_curves_rewritten", ".csv");
  write_exact(file, data, size);
  std::vector<Curve> curves;
  try {
    curves = read_curves(file);
  } catch (const Error&) {
    return;  // the documented way to refuse a file
  }
  check_curve_promises(curves);
  std::vector<Curve> again;
  try {
    write_curves(rewritten, curves);
    again = read_curves(rewritten);
  } catch (const Error& e) {
    throw Finding(std::string("write_curves output does not read back: ") + e.what());
  }
  if (again.size() != curves.size())
    throw Finding("write_curves output reads back as " + std::to_string(again.size()) + " curves, not " +
                  std::to_string(curves.size()));
  for (size_t k = 0; k < curves.size(); ++k)
    if (!same_curve(curves[k], again[k]))
      throw Finding("curve '" + curves[k].name + "' changes in a write/read round trip (reads back as '" +
                    again[k].name + "')");
}

}  // namespace creepdem::fuzz
