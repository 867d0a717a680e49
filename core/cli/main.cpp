// The creepdem command line: one executable, one subcommand per job. Each subcommand lives in its own
// file (cmd_*.cpp) and registers itself here.
#include "blas_threads.hpp"
#include "commands.hpp"

#include <creepdem/errors.hpp>
#include <creepdem/ranks.hpp>
#include <fmt/format.h>

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  creepdem::cli::quiet_blas_threads();
  CLI::App app{"creepdem: discrete element creep tests of asphalt mixtures"};
  app.require_subcommand(1);
  // Global options (--plugin-path) may also follow the subcommand: `creepdem plugins --plugin-path DIR`.
  // Set before the subcommands are added, which inherit it.
  app.fallthrough();
  app.set_version_flag("--version", std::string("creepdem ") + creepdem::cli::version());
  creepdem::cli::Common common;
  app.add_option("--plugin-path", common.plugin_path, "extra folder(s) to search for plugins")
      ->type_name("DIR")
      ->take_all();
  std::vector<std::function<int()>> actions;
  creepdem::cli::register_commands(app, common, actions);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  int rc = 1;
  try {
    for (auto* sub : app.get_subcommands())
      for (size_t k = 0; k < actions.size(); ++k)
        if (sub->get_name() == creepdem::cli::command_name(k)) rc = actions[k]();
  } catch (const creepdem::Error& e) {
    fmt::print(stderr, "creepdem: error: {}\n", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "creepdem: internal error: {}\n", e.what());
    rc = 3;
  }
  creepdem::ranks::finalize();
  return rc;
}
