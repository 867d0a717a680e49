// The engine side of the stage host API: owns the World for one run, the blackboard, results and the
// random stream, and hands stage plugins a creepdem_host_api table that acts on them.
#pragma once
#include <creepdem/faults.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/quasi_static.hpp>
#include <creepdem/stage_abi.h>
#include <creepdem/world.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <variant>
#include <vector>

namespace creepdem {

struct CurveRow {
  std::string curve;
  double time_s, stress_mpa, temperature_c, strain;
};

// A recorded time series: column names/units fixed at first record(), then one row per call.
struct TimeSeries {
  std::vector<std::string> names, units;
  std::vector<std::vector<double>> rows;
};

class StageHost {
 public:
  StageHost(const PluginRegistry& registry, uint64_t seed, double temperature_c, std::filesystem::path output_dir);
  ~StageHost();

  World world;
  std::map<std::string, std::vector<double>> arrays;    // blackboard
  std::map<std::string, std::string> texts;             // blackboard
  std::vector<std::pair<std::string, std::variant<double, std::string>>> results;  // summary.json, in order
  std::vector<CurveRow> curves;
  TimeSeries series;
  std::vector<std::string> log_lines;
  std::vector<std::pair<double, std::string>> snapshots;  // (time, label) taken

  // Runs one stage plugin with resolved parameters. Throws creepdem::Error with `where` and the stage's message.
  void run_stage(const LoadedPlugin& plugin, const ResolvedParams& params, const std::string& where);

  // Re-seeds the random stream (the runner does this per stage, from the run seed and the stage index,
  // so adding a stage does not change the random numbers of the others).
  void reseed(uint64_t seed) { rng_.seed(seed); }
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

  // Hooks the runner sets: progress display, snapshot writer, interrupt flag.
  std::function<void(double, const std::string&)> on_progress;
  std::function<void(const std::string&)> on_snapshot;
  std::function<void(const std::string&)> on_log;
  std::function<void()> on_checkpoint;  // a stage's safe point (api->checkpoint): the runner may write one
  const volatile int* interrupt_flag = nullptr;

  const creepdem_host_api* api() const;
  double temperature_c() const { return temperature_c_; }
  const std::filesystem::path& output_dir() const { return output_dir_; }
  const PluginRegistry& registry() const { return registry_; }

  // Error text for the C API (last_error).
  std::string last_error;

  // Numerical faults are looked for every `fault_check_interval` steps of run_steps; on a fault the run
  // stops with the monitor's message and an HDF5 snapshot to inspect (fault_step<N>.h5 in the output folder).
  FaultMonitor faults;
  uint64_t fault_check_interval = 100;
  void check_faults();
  // The world as an HDF5 snapshot in the output folder, with one run attribute saying why; returns its path.
  std::filesystem::path write_state(const std::string& file_name, const std::string& attribute,
                                    const std::string& value) const;

  // The quasi-static integrator, made on first use (it keeps a warm start between steps).
  std::unique_ptr<QuasiStaticSolver> quasi_static;
  QuasiStaticOptions quasi_static_options;  // what the quasi-static solver is made with (tests change them)
  bool quasi_static_logged = false;  // its linear solver (size, factor memory, time) was logged once

 private:
  const PluginRegistry& registry_;
  std::mt19937_64 rng_;
  double temperature_c_;
  std::filesystem::path output_dir_;
  std::string output_dir_text_;
};

}  // namespace creepdem
