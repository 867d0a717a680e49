// `creepdem demo`: placeholder until the pipeline runner lands.
#include <fmt/format.h>

#include "commands.hpp"

namespace creepdem::cli {

std::function<int()> add_demo_command(CLI::App& app, const Common& common) {
  app.add_subcommand("demo", "a small creep demonstration");
  return []() {
    fmt::print("demo: not implemented yet\n");
    return 0;
  };
}

}  // namespace creepdem::cli
