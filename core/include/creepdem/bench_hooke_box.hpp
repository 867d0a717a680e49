// The Hooke-box benchmark of the DEM anchors (/work/shared/anchors/perf, bench/README.md), run on the real
// engine: a periodic cube of spheres with linear (Hooke) contacts, friction and history, under affine
// uniaxial compression in z, as LAMMPS' `gran/hooke/history` + `fix deform 1 z trate -1 remap x`.
// A library function so that tests and the CLI (`creepdem bench hooke-box`) share one driver.
#pragma once
#include <creepdem/world.hpp>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <vector>

namespace creepdem {

// packing.txt: a header line `N L`, then N lines `id x y z r` (SI); the box is [0, L)^3.
struct Packing {
  double length = 0;
  std::vector<Vec3> pos;
  std::vector<double> radius;
};
Packing read_packing(const std::filesystem::path& file);

struct HookeBoxOptions {
  std::filesystem::path packing;
  std::vector<std::filesystem::path> plugin_dirs;  // searched for the `linear` contact plugin
  uint64_t steps = 5000;
  int threads = 0;          // OpenMP threads; 0 keeps the runtime's default
  uint64_t sample_every = 0;  // > 0: call on_sample every this many steps (untimed)
  // The anchors' benchmark (bench.lmp); change only to explore.
  double k_n = 1e4;             // N/m
  double k_t = 2857.142857;     // N/m
  double gamma_n = 8286.0;      // 1/s, F = m_eff gamma_n v_n
  double friction = 0.5;
  double density = 2500.0;      // kg/m^3
  double dt = 1e-6;             // s
  double strain_rate = -1.0;    // 1/s, true strain rate of the z length
  double skin = 1e-4;           // m, LAMMPS' `neighbor 0.1e-3 bin`
  bool lanes_law = true;        // false: the law called on input structs (ABI 1.1), not on arrays (ABI 1.2)
  bool batched_law = true;      // false: the law called once per contact, as for a plugin of ABI 1.0
  // false: the pair loop split evenly among threads, each running its own range only, as before 2026-12-20
  // (World::balance_threads and World::share_blocks)
  bool balance_threads = true;
  // On two or more threads: seconds the team's threads spin together just before the timed loop (0: none). On this
  // machine (a virtual one) a core that has been idle through the set-up, which runs on one thread, then loses
  // 2-5 ms at a time to the host for the loop's first 0.1-0.3 s (bench/README.md, "A cold second core"), while
  // LAMMPS' ranks poll MPI through their set-up and start their loop on busy cores. Untimed, and no physics.
  double warm_up_s = 0.3;
};

// One diagnostic point, measured as LAMMPS' thermo output at the end of a step.
struct HookeBoxSample {
  uint64_t step = 0;
  double pressure = 0;    // Pa, virial incl. kinetic part (LAMMPS `press`)
  double pzz = 0;         // Pa, the zz component
  size_t contacts = 0;    // pairs with r < R_i + R_j
  double kinetic_energy = 0;  // J, translational (LAMMPS `ke`)
};

struct HookeBoxResult {
  size_t particles = 0;
  uint64_t steps = 0;
  int threads = 0;
  HookeBoxSample first, last;  // step 0 and the final step
  double contacts_mean = 0;    // (first + last) / 2, as the anchors count them
  size_t pairs = 0;            // candidate pairs in the list at the end (within the skin)
  uint64_t neighbor_builds = 0;  // rebuilds during the timed loop
  double wall_s = 0;           // the step loop only: no set-up, no diagnostics
  double warm_up_s = 0;        // the threads' spin before it (HookeBoxOptions::warm_up_s), measured
  double cpu_s = 0;            // CPU time of all threads over the same loop (diagnostics subtracted as wall)
  double particle_steps_per_s = 0;
  double contact_updates_per_s = 0;  // contacts_mean * steps / wall_s
  double bytes_per_particle = 0;     // engine state per particle (all per-particle arrays)
  double bytes_per_pair = 0;         // pair-list storage per candidate pair
  double bytes_per_contact = 0;      // pair-list storage per contact (pairs / contacts * bytes_per_pair)
  std::vector<double> thread_shares;  // each thread's fraction of the pair loop at the end (empty: one thread)
  uint64_t thread_resplits = 0;       // times the pair loop was re-split to follow the threads' speeds
  uint64_t blocks_taken_over = 0;     // blocks of pairs a thread took from another's range
};

// Runs the benchmark. Throws creepdem::Error on a bad packing file or a missing plugin.
HookeBoxResult run_hooke_box(const HookeBoxOptions& options,
                             const std::function<void(const HookeBoxSample&)>& on_sample = {});

}  // namespace creepdem
