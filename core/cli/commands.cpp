#include "commands.hpp"

#include <creepdem/plugin_loader.hpp>

namespace creepdem::cli {

const char* version() { return "0.1.0"; }

std::vector<std::filesystem::path> Common::plugin_dirs() const {
  std::vector<std::filesystem::path> extra(plugin_path.begin(), plugin_path.end());
  return default_plugin_dirs(extra);
}

namespace {
std::vector<std::string>& names() {
  static std::vector<std::string> n;
  return n;
}
}  // namespace

std::string command_name(size_t k) { return names().at(k); }

void register_commands(CLI::App& app, Common& common, std::vector<std::function<int()>>& actions) {
  using Adder = std::function<int()> (*)(CLI::App&, const Common&);
  const std::pair<const char*, Adder> table[] = {
      {"run", &add_run_command},
      {"validate", &add_validate_command},
      {"report", &add_report_command},
      {"plugins", &add_plugins_command},
      {"bench", &add_bench_command},
      {"diagnose", &add_diagnose_command},
      {"demo", &add_demo_command},
  };
  for (const auto& [name, add] : table) {
    names().push_back(name);
    actions.push_back(add(app, common));
  }
}

}  // namespace creepdem::cli
