// `creepdem bench hooke-box ...`: see bench/README.md.
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include "commands.hpp"

namespace creepdem::cli {

std::function<int()> add_bench_command(CLI::App& app, const Common& common) {
  auto* sub = app.add_subcommand("bench", "performance benchmarks");
  sub->require_subcommand(1);
  auto* hb = sub->add_subcommand("hooke-box", "the Hooke-box benchmark of the DEM anchors (periodic, affine compression)");
  (void)hb;
  return [&common]() -> int { throw Error("bench hooke-box is not implemented yet"); };
}

}  // namespace creepdem::cli
