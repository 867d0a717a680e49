// A run gives the same numbers, to the bit, at any thread count (forces.cpp: every particle's and wall's sum is
// its pairs' terms added in pair order, however the pair list is split among threads).
//  - spheres of a 6:1 spread of radii and two-sphere clumps settling under gravity into a box of five walls,
//    frictional linear contacts, local damping, a neighbour rebuild on the way: 1, 2 and 3 threads give the same
//    positions, velocities, spins, clump states and wall forces after 600 steps;
//  - the 2- and 3-thread runs really split particles' sums between threads (the continued sums are exercised);
//  - the sums are the forces: every particle's force equals its pairs' forces added up directly (to rounding);
//  - the pair list split unevenly among the threads (as the balance to the threads' speeds splits it), with the
//    threads out of work taking over blocks of the others' ranges, gives the same run; the balance gives a thread
//    twice as slow per pair half the other's share, and does not re-split on a few percent of timing noise;
//  - the passes over the particles give each thread the particles whose sums it completes (particle_split):
//    every particle once, a continued one to the thread whose range holds its last pair.
#define BOOST_TEST_MODULE thread_independence
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/world.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

namespace creepdem {
struct WorldTestAccess {
  static size_t continued_sums(const World& w) { return w.continued_.size(); }
  // The continued sums thread t completes, and the last thread's head (blocks).
  static size_t continued_by(const World& w, size_t t) { return w.continued_start_[t + 1] - w.continued_start_[t]; }
  static size_t head_blocks(const World& w) { return w.head_blocks_; }
  static ParticleSplit particle_split(const World& w) { return w.particle_split(); }
  // The thread whose range of the pair list holds pair k, for the World's split (blocks of kPairBlock pairs).
  static size_t range_of(const World& w, size_t k) {
    if (k < w.head_blocks_ * World::kPairBlock) return w.split_threads_ - 1;  // a periodic box's head
    size_t t = 0;
    while (t + 1 < w.split_threads_ && k >= w.split_block_start_[t + 1] * World::kPairBlock) ++t;
    return t;
  }
  // The thread that should complete (and move) particle p: the one whose range holds its last pair; for a
  // particle without pairs, the thread of its index range.
  static size_t completer(const World& w, size_t p) {
    const uint32_t e0 = w.particle_incidence_start_[p], e1 = w.particle_incidence_start_[p + 1];
    if (e0 == e1) return p * w.split_threads_ / w.particles.size();
    return range_of(w, w.particle_incidence_[e1 - 1] & ~kIncidenceJSide);
  }
  // One balance step as after a force evaluation whose pair loop took `seconds_per_block[t]` per block on
  // thread t (times a noise factor); the split is redone at once when the balance asks for it.
  static void balance(World& w, const std::vector<double>& seconds_per_block, double noise = 1) {
    const size_t nt = seconds_per_block.size();
    if (w.split_threads_ != nt) w.split_sums(nt);
    for (size_t t = 0; t < nt; ++t) {  // each thread ran its own range (no tail blocks taken over)
      w.loop_blocks_[t] = double(w.range_blocks(t));
      w.loop_seconds_[t] = noise * seconds_per_block[t] * w.loop_blocks_[t];
    }
    w.balance_split();
    if (w.split_threads_ != nt) w.split_sums(nt);
  }
};
}  // namespace creepdem

using namespace creepdem;

namespace {

constexpr double kDensity = 2500, kBox = 8e-3;

struct Settled {
  std::vector<Vec3> pos, vel, omega, clump_pos, wall_force;
  uint64_t rebuilds = 0;
  size_t continued = 0;
  uint64_t taken_over = 0;  // blocks a thread took from another's range
};

World settling_box(const LoadedPlugin& linear) {
  World w;
  const double kn = 2e3;
  const auto params = resolve_params(
      linear.info(), {{"k_n", {kn, {}}}, {"k_s", {0.5 * kn, {}}}, {"friction", {0.4, {}}}, {"gamma_n", {3e3, {}}}},
      "test");
  const int model = w.add_model(&linear.info(), params.numbers);
  w.assign(kAggregate, kAggregate, model);
  w.assign_wall(kAggregate, model);
  auto wall = [&](const char* name, Vec3 point, Vec3 normal) {
    Wall x;
    x.name = name, x.point = point, x.normal = normal;
    w.walls.push_back(x);
  };
  wall("floor", Vec3::Zero(), Vec3::UnitZ());
  wall("x-", Vec3::Zero(), Vec3::UnitX());
  wall("x+", Vec3(kBox, 0, 0), -Vec3::UnitX());
  wall("y-", Vec3::Zero(), Vec3::UnitY());
  wall("y+", Vec3(0, kBox, 0), -Vec3::UnitY());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const double r_max = 0.3e-3;
  for (int p = 0; p < 2400; ++p) {
    const double r = 0.05e-3 + 0.25e-3 * u(rng);
    const Vec3 x(r_max + (kBox - 2 * r_max) * u(rng), r_max + (kBox - 2 * r_max) * u(rng), r_max + 2 * kBox * u(rng));
    const int a = w.particles.add_sphere(x, r, kDensity, kAggregate);
    if (p % 8 == 0) {  // every eighth a two-sphere clump
      const int b = w.particles.add_sphere(x + Vec3(0.8 * r, 0, 0.3 * r), 0.7 * r, kDensity, kAggregate);
      w.add_clump({a, b}, kDensity, 24);
    }
  }
  w.settings.gravity = Vec3(0, 0, -9.81);
  w.settings.local_damping = 0.2;
  w.settings.skin = 0.02e-3;
  w.settings.dt = 0.1 * std::sqrt(kDensity * 4.0 / 3.0 * M_PI * std::pow(0.05e-3, 3) / kn);
  w.min_work_per_thread = 0;  // these boxes are small; the tests are about the split among threads
  return w;
}

// `shares`: each thread's fraction of the pair list, fixed (none: balanced to the threads' speeds).
Settled settle(const LoadedPlugin& linear, int threads, const std::vector<double>& shares = {}) {
  omp_set_num_threads(threads);
  World w = settling_box(linear);
  // A wide skin: candidate pairs enough for a split into ranges of whole blocks (World::kPairBlock pairs) to leave
  // every thread a range, and borders whose particles continue their sums (the box's 2,700 spheres have some 300
  // pairs at its own skin: two blocks).
  w.settings.skin = 0.25e-3;
  if (!shares.empty()) w.balance_threads = false, w.set_thread_shares(shares);
  w.run(600);
  Settled s{w.particles.pos, w.particles.vel, w.particles.omega, {}, {}, w.neighbor_builds,
            WorldTestAccess::continued_sums(w), w.blocks_taken_over()};
  for (const auto& c : w.clumps) s.clump_pos.push_back(c.pos);
  for (const auto& x : w.walls) s.wall_force.push_back(x.force);
  return s;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// A run at several threads against the one-thread run: the same rebuilds and, to the bit, the same state.
void check_same_run(const Settled& many, const Settled& one) {
  BOOST_TEST(many.continued > 0u);  // the split really continued some particles' sums after the loop
  BOOST_TEST(many.rebuilds == one.rebuilds);
  BOOST_TEST(same_bits(many.pos, one.pos));
  BOOST_TEST(same_bits(many.vel, one.vel));
  BOOST_TEST(same_bits(many.omega, one.omega));
  BOOST_TEST(same_bits(many.clump_pos, one.clump_pos));
  BOOST_TEST(same_bits(many.wall_force, one.wall_force));
}

const LoadedPlugin& linear_plugin() {
  static const LoadedPlugin p = load_plugin_file(CREEPDEM_PLUGIN_DIR "/libcreepdem_linear.so");
  return p;
}

}  // namespace

BOOST_AUTO_TEST_CASE(one_two_and_three_threads_give_the_same_run) {
  const Settled one = settle(linear_plugin(), 1);
  BOOST_TEST(one.rebuilds > 1u);  // the pair list was rebuilt on the way (the sums' lists with it)
  double fz = 0;
  for (const auto& f : one.wall_force) fz += std::abs(f.z());
  BOOST_TEST(fz > 0.0);  // the floor carries load: the wall sums are tested
  for (int threads : {2, 3}) {
    const Settled many = settle(linear_plugin(), threads);
    BOOST_TEST_MESSAGE(threads << " threads: " << many.continued << " particles' sums continued after the pair loop");
    check_same_run(many, one);
  }
}

// A specimen with less than min_work_per_thread pairs and particles per thread steps on fewer threads.
BOOST_AUTO_TEST_CASE(a_small_specimen_steps_on_fewer_threads) {
  omp_set_num_threads(2);
  World w = settling_box(linear_plugin());
  BOOST_TEST(w.step_threads() == 2);  // min_work_per_thread 0: every thread
  w.compute_forces();
  const size_t work = w.pairs.size() + w.particles.size();
  BOOST_REQUIRE(work > 100u);
  w.min_work_per_thread = work + 1;  // not one thread's worth
  BOOST_TEST(w.step_threads() == 1);
  w.min_work_per_thread = work / 2;  // two threads' worth
  BOOST_TEST(w.step_threads() == 2);
  w.min_work_per_thread = work / 3;  // three threads' worth, but two threads
  BOOST_TEST(w.step_threads() == 2);
  BOOST_TEST(World{}.min_work_per_thread == 16384u);
}

BOOST_AUTO_TEST_CASE(the_sums_are_the_pairs_forces) {
  omp_set_num_threads(2);
  World w = settling_box(linear_plugin());
  w.settings.gravity = Vec3::Zero();  // the sums alone
  w.run(300);
  w.compute_forces();
  BOOST_REQUIRE(WorldTestAccess::continued_sums(w) > 0u);
  // Each pair's force on i is -fn n + fs and on j the opposite; the torques use the lever arm r - overlap / 2.
  const auto& P = w.particles;
  std::vector<Vec3> force(P.size(), Vec3::Zero()), torque(P.size(), Vec3::Zero());
  Vec3 on_walls = Vec3::Zero();
  for (size_t k = 0; k < w.pairs.size(); ++k) {
    if (!(w.pairs.flags[k] & kActive)) continue;
    const int32_t i = w.pairs.i[k], j = w.pairs.j[k];
    const Vec3 n = w.pairs.normal[k], s = w.pairs.fs[k], fi = -w.pairs.fn[k] * n + s;
    force[size_t(i)] += fi;
    torque[size_t(i)] += ((P.radius[size_t(i)] - 0.5 * w.pairs.overlap[k]) * n).cross(s);
    if (j >= 0) {
      force[size_t(j)] -= fi;
      torque[size_t(j)] += ((P.radius[size_t(j)] - 0.5 * w.pairs.overlap[k]) * n).cross(s);
    } else {
      on_walls -= fi;
    }
  }
  double worst = 0, scale = 0;
  for (size_t p = 0; p < P.size(); ++p) {
    worst = std::max({worst, (P.force[p] - force[p]).norm(), (P.torque[p] - torque[p]).norm() / 1e-3});
    scale = std::max(scale, force[p].norm());
  }
  BOOST_TEST_MESSAGE("largest difference " << worst << " N against forces up to " << scale << " N");
  BOOST_TEST(scale > 0.0);
  BOOST_TEST(worst <= 1e-12 * scale);
  Vec3 walls = Vec3::Zero();
  for (const auto& x : w.walls) walls += x.force;
  BOOST_TEST((walls - on_walls).norm() <= 1e-12 * on_walls.norm());
}

BOOST_AUTO_TEST_CASE(any_split_of_the_pair_list_gives_the_same_run) {
  const Settled one = settle(linear_plugin(), 1);
  const std::vector<std::vector<double>> splits{{0.15, 0.85}, {0.75, 0.25}, {0.6, 0.05, 0.35}};
  for (const auto& shares : splits) {
    const Settled many = settle(linear_plugin(), int(shares.size()), shares);
    BOOST_TEST_MESSAGE(shares.size() << " threads, first share " << shares[0] << ": " << many.continued
                                     << " particles' sums continued after the pair loop, " << many.taken_over
                                     << " blocks taken over from another thread's range");
    // A thread with a small range runs out of work first and takes over blocks (which and how many depends on
    // the timing; the result may not).
    BOOST_TEST(many.taken_over > 0u);
    check_same_run(many, one);
  }
}

// A cubic lattice of 4,096 touching spheres, shaken: a pair list of 11,520 pairs (45 blocks) to split.
World shaken_lattice(const LoadedPlugin& linear) {
  World w = settling_box(linear);
  w.particles = Particles{}, w.clumps.clear(), w.walls.clear();
  w.settings.gravity = Vec3::Zero();
  const double r = 0.1e-3;
  std::mt19937 rng(5);
  std::normal_distribution<double> speed(0, 0.01);
  for (int a = 0; a < 16; ++a)
    for (int b = 0; b < 16; ++b)
      for (int c = 0; c < 16; ++c) {
        const int p = w.particles.add_sphere(1.9 * r * Vec3(a + 1, b + 1, c + 1), r, kDensity, kAggregate);
        w.particles.vel[size_t(p)] = Vec3(speed(rng), speed(rng), speed(rng));
      }
  w.invalidate_pairs();
  return w;
}

// Positions and spins after 100 steps of the shaken lattice on `threads` threads (shares: as in settle).
std::pair<std::vector<Vec3>, std::vector<Vec3>> shake(int threads, const std::vector<double>& shares = {}) {
  omp_set_num_threads(threads);
  World w = shaken_lattice(linear_plugin());
  if (!shares.empty()) w.balance_threads = false, w.set_thread_shares(shares);
  w.run(100);
  BOOST_TEST_MESSAGE(threads << " threads: " << WorldTestAccess::continued_sums(w) << " of " << w.particles.size()
                             << " particles' sums continued after the pair loop, " << w.pairs.size() << " pairs, "
                             << w.blocks_taken_over() << " blocks taken over");
  if (shares.size() > 1 && shares[0] < 0.5) BOOST_TEST(w.blocks_taken_over() > 0u);
  return {w.particles.pos, w.particles.omega};
}

// The shaken lattice with its spheres added in random order, so that index order is no order in space (as in a
// specimen, whose clumps' members come before every mortar sphere); the pair list in index or in cell order
// (World::spatial_pair_order_from). After 100 steps on `threads` threads: positions, spins and continued sums.
struct Shuffled {
  std::vector<Vec3> pos, omega;
  size_t continued = 0;
};
Shuffled shake_shuffled(int threads, bool cell_order) {
  omp_set_num_threads(threads);
  World w = shaken_lattice(linear_plugin());
  std::vector<size_t> perm(w.particles.size());
  std::iota(perm.begin(), perm.end(), size_t(0));
  std::shuffle(perm.begin(), perm.end(), std::mt19937(7));
  Particles shuffled;
  for (const size_t p : perm) {
    const int q = shuffled.add_sphere(w.particles.pos[p], w.particles.radius[p], kDensity, kAggregate);
    shuffled.vel[size_t(q)] = w.particles.vel[p];
  }
  w.particles = shuffled;
  w.invalidate_pairs();
  w.spatial_pair_order_from = cell_order ? 1 : 0;
  // Even shares, not the threads' measured speeds: the continued sums' count depends on where the split falls.
  w.balance_threads = false, w.set_thread_shares(std::vector<double>(size_t(threads), 1.0));
  w.run(100);
  return {w.particles.pos, w.particles.omega, WorldTestAccess::continued_sums(w)};
}

// In cell order a thread's range of the pair list is a slab of the box: only the spheres at the slabs' faces
// have pairs in two ranges. The run is the same to the bit on any thread count, as in index order.
BOOST_AUTO_TEST_CASE(the_pair_list_in_cell_order_leaves_few_continued_sums) {
  const Shuffled one = shake_shuffled(1, true), two = shake_shuffled(2, true), three = shake_shuffled(3, true);
  BOOST_TEST(same_bits(two.pos, one.pos));
  BOOST_TEST(same_bits(two.omega, one.omega));
  BOOST_TEST(same_bits(three.pos, one.pos));
  const Shuffled by_index = shake_shuffled(2, false);
  BOOST_TEST_MESSAGE("continued sums on two threads of 4,096 spheres: " << two.continued << " in cell order, "
                                                                        << by_index.continued << " in index order");
  BOOST_TEST(two.continued > 0u);
  BOOST_TEST(8 * two.continued < by_index.continued);
}

// Each thread moves the particles whose sums it completes: with an uneven three-way split of the shaken lattice
// (and 16 spheres far from any other, which have no pairs), every particle is in exactly one thread's list,
// that of the range holding its last pair, in ascending order; without a split for the team (another team
// size), index ranges cover every particle once.
BOOST_AUTO_TEST_CASE(each_thread_moves_the_particles_whose_sums_it_completes) {
  omp_set_num_threads(3);
  World w = shaken_lattice(linear_plugin());
  for (int a = 0; a < 16; ++a) w.particles.add_sphere(Vec3(0.1 + 0.01 * a, 0.1, 0.1), 0.1e-3, kDensity, kAggregate);
  w.invalidate_pairs();
  w.balance_threads = false, w.set_thread_shares({0.5, 0.2, 0.3});
  w.run(2);
  const ParticleSplit split = WorldTestAccess::particle_split(w);
  BOOST_REQUIRE(split.list != nullptr);
  BOOST_TEST(split.threads == 3u);
  const size_t n = w.particles.size();
  std::vector<int> seen(n, 0);
  size_t wrong_thread = 0, unordered = 0, per_thread[3] = {0, 0, 0};
  for (size_t t = 0; t < 3; ++t) {
    size_t last = 0;
    bool first = true;
    const ParticleSplit::Part part = split.part(t, 3);
    for (size_t e = part.begin; e < part.end; ++e) {
      const size_t p = part.particle(e);
      ++seen[p], ++per_thread[t];
      wrong_thread += WorldTestAccess::completer(w, p) != t;
      unordered += !first && p <= last;
      last = p, first = false;
    }
  }
  BOOST_TEST_MESSAGE("particles per thread: " << per_thread[0] << ", " << per_thread[1] << ", " << per_thread[2]
                                              << "; continued sums " << WorldTestAccess::continued_sums(w));
  BOOST_TEST(std::count(seen.begin(), seen.end(), 1) == std::ptrdiff_t(n));
  BOOST_TEST(wrong_thread == 0u);
  BOOST_TEST(unordered == 0u);
  BOOST_TEST(WorldTestAccess::continued_sums(w) > 0u);
  for (size_t t = 0; t < 3; ++t) BOOST_TEST(per_thread[t] > 0u);
  // Another team size: index ranges.
  for (size_t nt : {1u, 2u, 4u}) {
    std::vector<int> covered(n, 0);
    for (size_t t = 0; t < nt; ++t) {
      const ParticleSplit::Part part = split.part(t, nt);
      for (size_t e = part.begin; e < part.end; ++e) ++covered[part.particle(e)];
    }
    BOOST_TEST(std::count(covered.begin(), covered.end(), 1) == std::ptrdiff_t(n));
  }
}

BOOST_AUTO_TEST_CASE(a_large_pair_list_split_any_way_gives_the_same_run) {
  const auto one = shake(1);
  for (const auto& shares : std::vector<std::vector<double>>{{}, {0.3, 0.7}, {0.5, 0.2, 0.3}}) {
    const auto many = shake(shares.empty() ? 2 : int(shares.size()), shares);
    BOOST_TEST(same_bits(many.first, one.first));
    BOOST_TEST(same_bits(many.second, one.second));
  }
}

// The shaken lattice in a periodic box of 16 spacings a side (every face sphere touches its images across the
// face), its pair list in cell order: the spheres at the two faces of the order's slowest axis have pairs at both
// ends of the list. On two or more threads the last thread also runs the list's head, first: it then completes the
// sums of those spheres itself, and each thread completes the continued sums of one border between ranges (without
// the head the last thread completed those of two).
struct PeriodicRun {
  std::vector<Vec3> pos, omega;
  size_t head = 0;
  std::vector<size_t> continued_by;
  uint64_t taken_over = 0;
};
PeriodicRun shake_periodic(int threads, const std::vector<double>& shares = {}) {
  omp_set_num_threads(threads);
  World w = shaken_lattice(linear_plugin());
  const double spacing = 1.9 * 0.1e-3;  // shaken_lattice's
  w.box.enabled = true, w.box.lo = Vec3::Constant(0.5 * spacing), w.box.hi = Vec3::Constant(16.5 * spacing);
  w.spatial_pair_order_from = 1;
  w.invalidate_pairs();
  if (!shares.empty()) w.balance_threads = false, w.set_thread_shares(shares);
  w.run(100);
  PeriodicRun run{w.particles.pos, w.particles.omega, WorldTestAccess::head_blocks(w), {}, w.blocks_taken_over()};
  if (threads > 1)
    for (size_t t = 0; t < size_t(threads); ++t) run.continued_by.push_back(WorldTestAccess::continued_by(w, t));
  BOOST_TEST_MESSAGE(threads << " threads, first share " << (shares.empty() ? 0.0 : shares[0]) << ": " << w.pairs.size()
                             << " pairs, head " << run.head << " blocks, " << run.taken_over << " blocks taken over");
  return run;
}

BOOST_AUTO_TEST_CASE(in_a_periodic_box_each_thread_completes_the_sums_of_one_border) {
  const PeriodicRun one = shake_periodic(1);
  BOOST_TEST(one.head == 0u);
  const std::vector<std::vector<double>> splits{{}, {0.5, 0.5}, {0.15, 0.85}, {0.75, 0.25}, {0.6, 0.05, 0.35}};
  for (const auto& shares : splits) {
    const PeriodicRun many = shake_periodic(shares.empty() ? 2 : int(shares.size()), shares);
    BOOST_TEST(many.head > 0u);
    for (size_t t = 0; t < many.continued_by.size(); ++t) {
      BOOST_TEST_MESSAGE("  thread " << t << " completes " << many.continued_by[t] << " continued sums");
      BOOST_TEST(many.continued_by[t] > 0u);
    }
    if (!shares.empty() && shares[0] < 0.5) BOOST_TEST(many.taken_over > 0u);
    BOOST_TEST(same_bits(many.pos, one.pos));
    BOOST_TEST(same_bits(many.omega, one.omega));
  }
}

BOOST_AUTO_TEST_CASE(the_split_follows_the_threads_speeds) {
  omp_set_num_threads(2);
  World w = shaken_lattice(linear_plugin());
  w.compute_forces();
  w.set_thread_shares({1, 1});  // an even split and a fresh window (not the timing of the evaluation above)
  BOOST_TEST_MESSAGE(w.pairs.size() << " pairs");
  BOOST_REQUIRE(w.pairs.size() > 10000u);
  // Thread 1 twice as slow per block: the shares go to 2/3 and 1/3, and stay there.
  for (int e = 0; e < 40; ++e) WorldTestAccess::balance(w, {1e-6, 2e-6});
  BOOST_REQUIRE(w.thread_shares().size() == 2u);
  // (within the 0.02 a share may move before the split is redone)
  BOOST_TEST(w.thread_shares()[0] == 2.0 / 3.0, boost::test_tools::tolerance(0.035));
  BOOST_TEST(w.thread_shares()[1] == 1.0 / 3.0, boost::test_tools::tolerance(0.07));
  const uint64_t resplits = w.thread_resplits();
  BOOST_TEST_MESSAGE(resplits << " re-splits to reach shares " << w.thread_shares()[0] << ", " << w.thread_shares()[1]);
  BOOST_TEST(resplits >= 1u);
  BOOST_TEST(resplits <= 10u);
  // Timing noise of +-3% on one evaluation in two: no re-split.
  for (int e = 0; e < 40; ++e) WorldTestAccess::balance(w, {1e-6, 2e-6}, e % 2 ? 1.03 : 0.97);
  BOOST_TEST(w.thread_resplits() == resplits);
  // The other way round: thread 0 becomes three times as slow as thread 1.
  for (int e = 0; e < 60; ++e) WorldTestAccess::balance(w, {3e-6, 1e-6});
  BOOST_TEST(w.thread_shares()[0] == 0.25, boost::test_tools::tolerance(0.1));
  // Shares set by hand are normalised, and a bad one is refused.
  w.set_thread_shares({1, 3});
  BOOST_TEST(w.thread_shares()[0] == 0.25, boost::test_tools::tolerance(1e-12));
  BOOST_CHECK_THROW(w.set_thread_shares({1, 0}), Error);
  BOOST_CHECK_THROW(w.set_thread_shares({}), Error);
}
