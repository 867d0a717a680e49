// Guards against gross regressions, never timing assertions. Speed: the Hooke-box benchmark's contact updates per
// second on one thread, in units of this machine's memory triad rate measured in the same run (so a slower or
// busier machine moves both), must stay within 3x of the ratio recorded here. Set up by hand so that a
// regression of the force loop (an accidental O(N^2) search, a debug build, a lost vectorisation, a lock in
// the hot loop) fails CI while noise does not. Throughput itself is reported by bench/, not tested. Memory: a
// 1,000,000-particle bonded specimen must build and step in under 4 GiB (the peak resident memory).
#define BOOST_TEST_MODULE perf_guard
#include <boost/test/unit_test.hpp>
#include <creepdem/bench_bonded_block.hpp>
#include <creepdem/bench_hooke_box.hpp>

#include <algorithm>
#include <chrono>
#include <vector>

namespace {

// Bytes per second of a[i] = b[i] + s c[i] over arrays far larger than the caches (best of five).
double triad_bytes_per_s() {
  const size_t n = size_t(1) << 23;  // 8 Mi doubles: 64 MiB per array
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  double best = 1e30;
  for (int rep = 0; rep < 5; ++rep) {
    const auto t0 = std::chrono::steady_clock::now();
    const double s = 1.0 + 1e-9 * rep;
    for (size_t i = 0; i < n; ++i) a[i] = b[i] + s * c[i];
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    BOOST_REQUIRE(a[n / 2] > 0);  // keeps the loop
  }
  return 3.0 * sizeof(double) * double(n) / best;
}

// Measured on the development machine (2-core AMD EPYC VM, 2026-12-18, Release build): the triad bytes per contact
// update that `build/bin/test_perf_guard --log_level=message` prints, 1,657 to 1,805 over five runs (two of them
// side by side; triad 28-31 GB/s, 16-18 M contact updates/s). The guard fails above three times this.
constexpr double kRecordedTriadBytesPerUpdate = 1750.0;

}  // namespace

BOOST_AUTO_TEST_CASE(hooke_box_throughput_has_not_collapsed_against_the_memory_triad) {
  creepdem::HookeBoxOptions o;
  o.packing = CREEPDEM_SOURCE_DIR "/bench/data/hooke_box_packing.txt";
  o.plugin_dirs = {CREEPDEM_PLUGIN_DIR};
  o.steps = 400;
  o.threads = 1;
  const double triad_before = triad_bytes_per_s();
  const creepdem::HookeBoxResult r = creepdem::run_hooke_box(o);
  const double triad = std::max(triad_before, triad_bytes_per_s());  // the better of the two, around the run
  const double bytes_per_update = triad / r.contact_updates_per_s;
  BOOST_TEST_MESSAGE("triad " << triad / 1e9 << " GB/s; Hooke box " << r.contact_updates_per_s / 1e6
                              << " M contact updates/s (" << r.particles << " particles, " << r.steps << " steps, "
                              << r.wall_s << " s): " << bytes_per_update << " triad bytes per contact update (recorded "
                              << kRecordedTriadBytesPerUpdate << ", limit " << 3 * kRecordedTriadBytesPerUpdate << ")");
  BOOST_TEST(r.contact_updates_per_s > 0);
  BOOST_TEST(bytes_per_update < 3 * kRecordedTriadBytesPerUpdate);
}

BOOST_AUTO_TEST_CASE(a_million_particle_bonded_block_builds_and_steps_in_4_gib) {
  // The performance issue's memory limit, checked where it is cheap: 1,000,188 spheres in an FCC block, every
  // neighbour contact bonded with the Burger's law, two explicit steps (the pair list's build is the peak:
  // the new list is merged from the old). Measured 1,594 MiB here in this test, 2,000 MiB from the CLI on two
  // threads (bench/README.md).
  creepdem::BondedBlockOptions o;
  o.plugin_dirs = {CREEPDEM_PLUGIN_DIR};
  o.steps = 2;
  const creepdem::BondedBlockResult r = creepdem::run_bonded_block(o);
  BOOST_TEST_MESSAGE("peak resident memory " << r.peak_rss_bytes / 1048576.0 << " MiB for " << r.particles
                                             << " particles, " << r.bonded_contacts << " bonded contacts");
  BOOST_TEST(r.particles >= 1000000u);
  BOOST_TEST(r.bonded_contacts > 5 * r.particles);  // FCC: 12 neighbours a sphere, fewer at the faces
  BOOST_TEST(r.peak_rss_bytes < 4.0 * 1024 * 1024 * 1024);
  BOOST_TEST(r.max_speed < 1.0);  // it stepped without blowing up
}
