// Small file helpers shared by the tests that read what a run wrote.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace test_files {

// The whole file (empty when it cannot be read: the assertion on its content then fails and says so).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A run's summary.json results without its timings (which differ between any two runs of the same thing).
inline nlohmann::json results_without_timings(const std::filesystem::path& run_dir) {
  auto r = nlohmann::json::parse(slurp(run_dir / "summary.json"))["results"];
  for (auto it = r.begin(); it != r.end();)
    it = (it.key().find("wall") != std::string::npos || it.key().find("seconds") != std::string::npos ||
          it.key().find("_time_s") != std::string::npos)
             ? r.erase(it)
             : std::next(it);
  return r;
}

// How many stages of a run came from the specimen cache (its summary marks them).
inline size_t stages_from_cache(const std::filesystem::path& run_dir) {
  size_t n = 0;
  const auto summary = nlohmann::json::parse(slurp(run_dir / "summary.json"));  // kept: the loop refers into it
  for (const auto& st : summary["stages"]) n += st.value("from_specimen_cache", false) ? 1 : 0;
  return n;
}

// A small real specimen (10 mm cube, 2.5 mm mortar spheres; about 100 particles) from the first four stages of
// every study, for tests of what the runner does with a whole pipeline (resume, specimen cache, a prepared
// specimen): append the loading and postprocess stages.
inline const char* kSmallSpecimenStages = R"(stages:
  - plugin: gradation
    params: {sieves: "2.36:100,1.18:99,0.075:16.9", lx: 10 mm, ly: 10 mm, lz: 10 mm, mortar_diameter: 2.5 mm}
  - plugin: clumps
  - plugin: mortar_fill
    params: {float_passes: 1, min_contacts: 0, relax_steps: 200, press_updates: 2, press_chunks: 2}
  - plugin: contact_assignment
)";

}  // namespace test_files
