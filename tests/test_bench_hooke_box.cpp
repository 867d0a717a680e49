// The Hooke-box benchmark driver against LAMMPS' numbers for the same start file (bench/data is
// /work/shared/anchors/perf/packing.txt): step 0 is pure geometry and stiffness, step 200 tests the
// dynamics (damping, friction with history, rotation, affine compression). LAMMPS values below are from
// `lmp -var nsteps 500 -in bench.lmp` with `thermo 100` and `%.9g` (bench/README.md).
#define BOOST_TEST_MODULE bench_hooke_box
#include <boost/test/unit_test.hpp>
#include <creepdem/bench_hooke_box.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

using namespace creepdem;
namespace tt = boost::test_tools;

namespace {

HookeBoxOptions options(uint64_t steps, int threads) {
  HookeBoxOptions o;
  o.packing = CREEPDEM_SOURCE_DIR "/bench/data/hooke_box_packing.txt";
  o.plugin_dirs = {CREEPDEM_PLUGIN_DIR};
  o.steps = steps;
  o.threads = threads;
  return o;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// LAMMPS 29 Sep 2021 (gran/hooke/history, fix deform ... remap x), 1 rank.
constexpr double kLammpsPressure0 = 55748.6687;    // Pa, step 0
constexpr double kLammpsContacts0 = 68072;
constexpr double kLammpsPressure200 = 56563.0623;  // Pa, step 200
constexpr double kLammpsContacts200 = 68119;

}  // namespace

BOOST_AUTO_TEST_CASE(packing_file_is_read) {
  const Packing p = read_packing(CREEPDEM_SOURCE_DIR "/bench/data/hooke_box_packing.txt");
  BOOST_TEST(p.pos.size() == 20000u);
  BOOST_TEST(p.length == 2.525641783437e-02, tt::tolerance(1e-12));
  BOOST_TEST(p.radius[123] == 5e-4, tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(step0_and_step200_match_lammps) {
  std::vector<HookeBoxSample> trace;
  HookeBoxOptions o = options(200, 1);
  o.sample_every = 50;
  const HookeBoxResult r = run_hooke_box(o, [&](const HookeBoxSample& s) { trace.push_back(s); });
  BOOST_TEST_REQUIRE(trace.size() == 5u);  // steps 0, 50, 100, 150, 200

  // Step 0: no motion yet, so this checks contact detection, periodic images, k_n and the virial.
  BOOST_TEST(r.first.pressure == kLammpsPressure0, tt::tolerance(1e-6));
  BOOST_TEST(std::abs(double(r.first.contacts) - kLammpsContacts0) <= 2.0);

  // Step 200: 0.02 % axial strain, pressure up by 1.5 %. The two codes differ only in the lever arm of
  // the contact point (creepdem: R - overlap/2, LAMMPS: R) and in how the shear history is turned into the
  // tangent plane, which moves the pressure by about 2e-7 relative here.
  BOOST_TEST(r.last.step == 200u);
  BOOST_TEST(r.last.pressure == kLammpsPressure200, tt::tolerance(2e-5));
  BOOST_TEST(std::abs(double(r.last.contacts) - kLammpsContacts200) <= 0.0005 * kLammpsContacts200);

  // The pressure rises at every sample as the box is compressed.
  for (size_t k = 1; k < trace.size(); ++k) BOOST_TEST(trace[k].pressure > trace[k - 1].pressure + 150.0);
  BOOST_TEST(r.contacts_mean == 0.5 * double(r.first.contacts + r.last.contacts));
  BOOST_TEST(r.wall_s > 0.0);
}

BOOST_AUTO_TEST_CASE(same_thread_count_is_bit_identical) {
  // Two threads split the pair list and add their force sums in a fixed order: no run-to-run noise.
  const HookeBoxResult a = run_hooke_box(options(20, 2));
  const HookeBoxResult b = run_hooke_box(options(20, 2));
  BOOST_TEST(same_bits(a.last.pressure, b.last.pressure));
  BOOST_TEST(same_bits(a.last.kinetic_energy, b.last.kinetic_energy));
  BOOST_TEST(a.last.contacts == b.last.contacts);
  // One thread sums in another order: equal to round-off only.
  const HookeBoxResult c = run_hooke_box(options(20, 1));
  BOOST_TEST(c.last.pressure == a.last.pressure, tt::tolerance(1e-9));
  BOOST_TEST(c.last.kinetic_energy == a.last.kinetic_energy, tt::tolerance(1e-6));
}

// The warm-up before the timed loop (the threads spinning together) runs on two threads or more only, for at least
// the time asked, and changes nothing in the run.
BOOST_AUTO_TEST_CASE(the_warm_up_spins_the_threads_and_leaves_the_run_as_it_is) {
  HookeBoxOptions cold = options(20, 2), warm = options(20, 2), alone = options(20, 1);
  cold.warm_up_s = 0, warm.warm_up_s = 0.05, alone.warm_up_s = 0.05;
  const HookeBoxResult a = run_hooke_box(cold), b = run_hooke_box(warm), c = run_hooke_box(alone);
  BOOST_TEST(a.warm_up_s == 0.0);
  BOOST_TEST(b.warm_up_s >= 0.05);
  BOOST_TEST(b.warm_up_s < 5.0);
  BOOST_TEST(c.warm_up_s == 0.0);
  BOOST_TEST(same_bits(a.last.pressure, b.last.pressure));
  BOOST_TEST(same_bits(a.last.kinetic_energy, b.last.kinetic_energy));
}

BOOST_AUTO_TEST_CASE(law_calls_on_blocks_give_the_per_contact_calls_forces) {
  // The law's batched call on input structs (ABI 1.1) and one call per contact (a plugin of ABI 1.0): the same
  // arithmetic in the same order, so the same bits after 20 steps of every contact of the box. The call on arrays
  // (ABI 1.2, the default: the force loop's lanes path, whose relative motion is vectorised and may round its fused
  // multiply-adds differently) to round-off; on one thread and on two.
  for (int threads : {1, 2}) {
    HookeBoxOptions batched = options(20, threads), single = options(20, threads);
    batched.lanes_law = false;
    single.batched_law = false;
    const HookeBoxResult a = run_hooke_box(options(20, threads)), b = run_hooke_box(batched),
                         c = run_hooke_box(single);
    BOOST_TEST(b.last.contacts > 60000u);
    BOOST_TEST(same_bits(b.last.pressure, c.last.pressure));
    BOOST_TEST(same_bits(b.last.kinetic_energy, c.last.kinetic_energy));
    BOOST_TEST(b.last.contacts == c.last.contacts);
    BOOST_TEST(a.last.pressure == b.last.pressure, tt::tolerance(1e-12));
    BOOST_TEST(a.last.kinetic_energy == b.last.kinetic_energy, tt::tolerance(1e-9));
    BOOST_TEST(a.last.contacts == b.last.contacts);
  }
}
