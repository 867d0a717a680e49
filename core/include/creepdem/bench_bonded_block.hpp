// Memory and speed of a large bonded specimen: an FCC block of spheres (just touching, every neighbour contact
// bonded, the paper's mortar-mortar Burger's law at 40 C), built in a World and stepped explicitly. What the
// performance issue asks of a 1,000,000-particle bonded specimen: that it builds and steps in under 4 GiB.
// `creepdem bench bonded-block`; bench/README.md.
#pragma once
#include <creepdem/world.hpp>

#include <cstdint>
#include <filesystem>
#include <vector>

namespace creepdem {

struct BondedBlockOptions {
  size_t particles = 1000000;  // at least; the block is 4 m^3 spheres for the smallest m that reaches it
  uint64_t steps = 20;
  int threads = 0;  // 0 keeps the runtime's default
  std::vector<std::filesystem::path> plugin_dirs;  // searched for the `burgers` contact plugin
  double radius = 0.5e-3;  // m: the paper's L = 1 mm spheres
};

struct BondedBlockResult {
  size_t particles = 0, bonded_contacts = 0, pairs = 0;
  int threads = 0;
  uint64_t steps = 0;
  double build_s = 0;             // lattice, pair list and bonds
  double step_s = 0;              // wall time of the steps
  double particle_steps_per_s = 0, contact_updates_per_s = 0;
  double peak_rss_bytes = 0;      // the process's peak resident memory (getrusage), plugins and all
  double bytes_per_particle = 0, bytes_per_pair = 0;  // the engine's arrays (as the Hooke box counts them)
  double max_speed = 0;           // m/s at the end (the bonds start nearly unstressed: next to none)
};

// Throws creepdem::Error on a missing plugin.
BondedBlockResult run_bonded_block(const BondedBlockOptions& options);

}  // namespace creepdem
