#pragma once
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace creepdem::cli {

// Options every subcommand shares.
struct Common {
  std::vector<std::string> plugin_path;
  std::vector<std::filesystem::path> plugin_dirs() const;
};

const char* version();
// Registers every subcommand; actions[k] runs the k-th, named command_name(k).
void register_commands(CLI::App& app, Common& common, std::vector<std::function<int()>>& actions);
std::string command_name(size_t k);

// Each subcommand: adds itself to `app` and returns its action.
std::function<int()> add_plugins_command(CLI::App& app, const Common& common);
std::function<int()> add_bench_command(CLI::App& app, const Common& common);
std::function<int()> add_demo_command(CLI::App& app, const Common& common);
std::function<int()> add_run_command(CLI::App& app, const Common& common);
std::function<int()> add_validate_command(CLI::App& app, const Common& common);
std::function<int()> add_report_command(CLI::App& app, const Common& common);
std::function<int()> add_diagnose_command(CLI::App& app, const Common& common);

}  // namespace creepdem::cli
