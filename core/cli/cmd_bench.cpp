// `creepdem bench hooke-box --packing FILE --steps N [--threads T] [--json]`: the DEM anchors' Hooke-box
// benchmark on the real engine (see bench/README.md and creepdem/bench_hooke_box.hpp). JSON prints pressures
// and energies in shortest round-trip form, so two runs can be compared bit for bit.
// `creepdem bench bonded-block [--particles N] [--steps S] [--threads T]`: memory and speed of a large bonded
// specimen (creepdem/bench_bonded_block.hpp).
#include <creepdem/bench_bonded_block.hpp>
#include <creepdem/bench_hooke_box.hpp>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <memory>

#include "commands.hpp"

namespace creepdem::cli {

namespace {
struct BenchArgs {
  std::string packing;
  uint64_t steps = 5000;
  int threads = 0;
  uint64_t sample_every = 0;
  bool json = false, per_contact_law = false, batched_law = false, static_split = false;
  double warm_up_ms = HookeBoxOptions{}.warm_up_s * 1e3;
};

// "0.58 0.42" (or "-" on one thread).
std::string shares_text(const std::vector<double>& shares) {
  std::string s;
  for (double x : shares) s += fmt::format("{}{:.3f}", s.empty() ? "" : " ", x);
  return s.empty() ? "-" : s;
}

void print_text(const HookeBoxResult& r) {
  fmt::print("particles              {}\n", r.particles);
  fmt::print("steps                  {}\n", r.steps);
  fmt::print("threads                {}\n", r.threads);
  fmt::print("contacts (mean)        {:.1f}  (step 0: {}, step {}: {})\n", r.contacts_mean, r.first.contacts,
             r.last.step, r.last.contacts);
  fmt::print("pressure (end)         {:.2f} Pa  (step 0: {:.2f} Pa)\n", r.last.pressure, r.first.pressure);
  fmt::print("kinetic energy (end)   {:.6g} J\n", r.last.kinetic_energy);
  fmt::print("pairs in list (end)    {}\n", r.pairs);
  fmt::print("neighbor builds        {}\n", r.neighbor_builds);
  fmt::print("wall (step loop)       {:.3f} s  (CPU {:.3f} s, all threads)\n", r.wall_s, r.cpu_s);
  if (r.warm_up_s > 0)
    fmt::print("warm-up (untimed)      {:.3f} s  (the threads spinning before the loop)\n", r.warm_up_s);
  fmt::print("pair-loop shares       {}  ({} re-splits, {} blocks taken over)\n", shares_text(r.thread_shares),
             r.thread_resplits, r.blocks_taken_over);
  fmt::print("particle-steps/s       {:.4g}\n", r.particle_steps_per_s);
  fmt::print("contact updates/s      {:.4g}\n", r.contact_updates_per_s);
  fmt::print("bytes per particle     {:.0f}\n", r.bytes_per_particle);
  fmt::print("bytes per pair         {:.0f}  ({:.1f} per contact)\n", r.bytes_per_pair, r.bytes_per_contact);
}

void print_json(const HookeBoxResult& r) {
  fmt::print("{{\"particles\": {}, \"contacts\": {}, \"pressure_pa\": {}, \"wall_s\": {:.6f}, "
             "\"particle_steps_per_s\": {:.6g}, \"contact_updates_per_s\": {:.6g}, \"steps\": {}, \"threads\": {}, "
             "\"neighbor_builds\": {}, \"bytes_per_particle\": {:.1f}, \"bytes_per_contact\": {:.1f}, "
             "\"bytes_per_pair\": {:.1f}, \"pairs\": {}, \"contacts_first\": {}, \"contacts_last\": {}, "
             "\"pressure_step0_pa\": {}, \"pzz_pa\": {}, \"kinetic_energy_j\": {}, \"cpu_s\": {:.6f}, "
             "\"thread_shares\": [{}], \"thread_resplits\": {}, \"blocks_taken_over\": {}, \"warm_up_s\": {:.3f}}}\n",
             r.particles, r.contacts_mean, r.last.pressure, r.wall_s, r.particle_steps_per_s,
             r.contact_updates_per_s, r.steps, r.threads, r.neighbor_builds, r.bytes_per_particle,
             r.bytes_per_contact, r.bytes_per_pair, r.pairs, r.first.contacts, r.last.contacts, r.first.pressure,
             r.last.pzz, r.last.kinetic_energy, r.cpu_s, fmt::join(r.thread_shares, ", "), r.thread_resplits,
             r.blocks_taken_over, r.warm_up_s);
}
}  // namespace

namespace {
// `bench bonded-block`: registers the subcommand; returns it and its action.
std::pair<CLI::App*, std::function<int()>> add_bonded_block(CLI::App& bench, const Common& common) {
  auto* bb = bench.add_subcommand("bonded-block", "memory and speed of a large bonded specimen (FCC, Burger's contacts)");
  auto o = std::make_shared<BondedBlockOptions>();
  bb->add_option("--particles", o->particles, "spheres (at least; an FCC block of 4 m^3)")->capture_default_str()
      ->check(CLI::Range(size_t(4), size_t(200000000)));
  bb->add_option("--steps", o->steps, "explicit time steps to run")->capture_default_str();
  bb->add_option("--threads", o->threads, "OpenMP threads (0: the runtime's default)")->capture_default_str();
  return {bb, [o, &common] {
    o->plugin_dirs = common.plugin_dirs();
    const BondedBlockResult r = run_bonded_block(*o);
    fmt::print("particles              {}\n", r.particles);
    fmt::print("bonded contacts        {}  ({} pairs in the list)\n", r.bonded_contacts, r.pairs);
    fmt::print("threads                {}\n", r.threads);
    fmt::print("build                  {:.2f} s  (lattice, pair list, bonds)\n", r.build_s);
    fmt::print("steps                  {} in {:.2f} s  ({:.4g} particle-steps/s, {:.4g} contact updates/s)\n",
               r.steps, r.step_s, r.particle_steps_per_s, r.contact_updates_per_s);
    fmt::print("peak memory            {:.0f} MiB  ({:.0f} B per particle, all in)\n", r.peak_rss_bytes / 1048576.0,
               r.peak_rss_bytes / double(r.particles));
    fmt::print("engine arrays          {:.0f} B per particle, {:.0f} B per pair\n", r.bytes_per_particle,
               r.bytes_per_pair);
    fmt::print("largest speed (end)    {:.3g} m/s\n", r.max_speed);
    return 0;
  }};
}
}  // namespace

std::function<int()> add_bench_command(CLI::App& app, const Common& common) {
  auto* sub = app.add_subcommand("bench", "performance benchmarks");
  sub->require_subcommand(1);
  const auto [bonded_block, run_bonded] = add_bonded_block(*sub, common);
  auto* hb = sub->add_subcommand("hooke-box", "the Hooke-box benchmark of the DEM anchors (periodic, affine compression)");
  auto args = std::make_shared<BenchArgs>();
  hb->add_option("--packing", args->packing, "packing file: 'N L' then 'id x y z r' lines (SI)")
      ->required()
      ->check(CLI::ExistingFile);
  hb->add_option("--steps", args->steps, "time steps to run")->capture_default_str();
  hb->add_option("--threads", args->threads, "OpenMP threads (0: the runtime's default)")->capture_default_str();
  hb->add_option("--sample-every", args->sample_every,
                 "print step, pressure, contacts every this many steps (untimed; text output only)");
  hb->add_flag("--json", args->json, "print one JSON object");
  hb->add_flag("--per-contact-law", args->per_contact_law,
               "call the contact law once per contact (as for a plugin of ABI 1.0), not once per block: what the "
               "batched call gains");
  hb->add_flag("--batched-law", args->batched_law,
               "call the contact law once per block on input structs (ABI 1.1), not on arrays (ABI 1.2): what the "
               "lanes call gains");
  hb->add_flag("--static-split", args->static_split,
               "split the pair loop evenly among threads, each running its own range only, instead of by their "
               "measured speeds with idle threads taking over blocks: what the balance gains (same forces)");
  hb->add_option("--warm-up-ms", args->warm_up_ms,
                 "on two or more threads, ms the threads spin together before the timed loop (0: none), so that the "
                 "loop starts on busy cores as LAMMPS' ranks do (bench/README.md, \"A cold second core\")")
      ->check(CLI::Range(0.0, 60000.0))
      ->capture_default_str();
  return [args, &common, bonded_block = bonded_block, run_bonded = run_bonded]() -> int {
    if (bonded_block->parsed()) return run_bonded();
    HookeBoxOptions o;
    o.packing = args->packing;
    o.plugin_dirs = common.plugin_dirs();
    o.steps = args->steps;
    o.threads = args->threads;
    o.batched_law = !args->per_contact_law;
    o.lanes_law = !args->per_contact_law && !args->batched_law;
    o.balance_threads = !args->static_split;
    o.warm_up_s = args->warm_up_ms * 1e-3;
    o.sample_every = args->json ? 0 : args->sample_every;
    auto trace = [](const HookeBoxSample& s) {
      fmt::print("step {:>7}  pressure {:.4f} Pa  pzz {:.4f} Pa  contacts {}  ke {:.9g} J\n", s.step, s.pressure,
                 s.pzz, s.contacts, s.kinetic_energy);
    };
    const HookeBoxResult r = run_hooke_box(o, o.sample_every > 0 ? std::function<void(const HookeBoxSample&)>(trace)
                                                                 : std::function<void(const HookeBoxSample&)>());
    if (args->json) print_json(r);
    else print_text(r);
    return 0;
  };
}

}  // namespace creepdem::cli
