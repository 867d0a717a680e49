// The broad phase (World::rebuild_pairs) finds exactly the pairs a brute-force search finds: every pair of spheres
// closer than r_i + r_j + skin, with the periodic image that brings them closest, and nothing else.
//  - open box: spheres of radii 0.05-1 mm (a 20:1 spread, as clump members beside mortar spheres), plus one sphere
//    far away, so that the grid (at most 1024 cells a side) clamps what lies beyond it;
//  - open box with spheres flung metres away along all three axes (the grid must not grow to 1024^3 cells);
//  - periodic box: the same spread, the pairs across every face, edge and corner;
//  - two threads and one give the same list;
//  - in cell order (World::spatial_pair_order_from) the same pairs, grouped in space, and a rebuild after the
//    particles' order has changed keeps every pair's history and the bonds beyond the skin.
#define BOOST_TEST_MODULE broad_phase
#include <boost/test/unit_test.hpp>
#include <creepdem/world.hpp>
#include <omp.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <tuple>

using namespace creepdem;

namespace {
using Pair = std::tuple<int32_t, int32_t, int, int, int>;  // i, j, image of j (box lengths)

World random_spheres(bool periodic, size_t n, uint32_t seed) {
  World w;
  w.box.enabled = periodic;
  w.box.lo = Vec3::Zero();
  w.box.hi = Vec3(8e-3, 6e-3, 5e-3);
  w.settings.skin = 1e-4;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  for (size_t p = 0; p < n; ++p) {
    const Vec3 x(u(rng) * w.box.hi[0], u(rng) * w.box.hi[1], u(rng) * w.box.hi[2]);
    const double r = u(rng) < 0.1 ? 0.6e-3 + 0.4e-3 * u(rng) : 0.05e-3 + 0.25e-3 * u(rng);
    w.particles.add_sphere(x, r, 2500, 0);
  }
  return w;
}

std::set<Pair> listed(const World& w) {
  std::set<Pair> s;
  for (size_t k = 0; k < w.pairs.size(); ++k)
    if (w.pairs.j[k] >= 0)
      s.emplace(w.pairs.i[k], w.pairs.j[k], w.pairs.image[0][k], w.pairs.image[1][k], w.pairs.image[2][k]);
  return s;
}

std::set<Pair> brute_force(const World& w) {
  const auto& P = w.particles;
  const Vec3 L = w.box.length();
  std::set<Pair> s;
  for (size_t i = 0; i < P.size(); ++i)
    for (size_t j = i + 1; j < P.size(); ++j) {
      const double reach = P.radius[i] + P.radius[j] + w.skin();
      for (int a = -1; a <= 1; ++a)
        for (int b = -1; b <= 1; ++b)
          for (int c = -1; c <= 1; ++c) {
            if (!w.box.enabled && (a || b || c)) continue;
            const Vec3 d = P.pos[j] - P.pos[i] + Vec3(a * L[0], b * L[1], c * L[2]);
            if (d.squaredNorm() < reach * reach) s.emplace(int32_t(i), int32_t(j), a, b, c);
          }
    }
  return s;
}
}  // namespace

BOOST_AUTO_TEST_CASE(open_box_with_a_far_sphere_matches_brute_force) {
  World w = random_spheres(false, 1500, 1);
  w.particles.add_sphere(Vec3(5.0, 0.002, 0.002), 0.3e-3, 2500, 0);  // 5 m away: the grid is capped there
  w.particles.add_sphere(Vec3(5.0 + 0.5e-3, 0.002, 0.002), 0.3e-3, 2500, 0);  // and touches this one
  w.rebuild_pairs();
  const auto expected = brute_force(w), found = listed(w);
  BOOST_TEST(expected.size() > 1500u);
  BOOST_TEST(expected.count(Pair(1500, 1501, 0, 0, 0)) == 1u);
  BOOST_TEST(found.size() == expected.size());
  BOOST_TEST((found == expected));
}

BOOST_AUTO_TEST_CASE(spheres_far_on_every_axis_keep_the_grid_small) {
  World w = random_spheres(false, 1500, 4);
  for (const Vec3& far : {Vec3(3, 0, 0), Vec3(0, -3, 0), Vec3(0, 0, 3), Vec3(3, 3, 3)}) {
    w.particles.add_sphere(far, 0.3e-3, 2500, 0);
    w.particles.add_sphere(far + Vec3(0, 0, 0.5e-3), 0.3e-3, 2500, 0);  // a touching pair out there
  }
  w.rebuild_pairs();
  const auto expected = brute_force(w), found = listed(w);
  BOOST_TEST(expected.count(Pair(1506, 1507, 0, 0, 0)) == 1u);
  BOOST_TEST((found == expected));
}

BOOST_AUTO_TEST_CASE(periodic_box_matches_brute_force_with_images) {
  World w = random_spheres(true, 1500, 2);
  w.rebuild_pairs();
  const auto expected = brute_force(w), found = listed(w);
  size_t across = 0;
  for (const auto& [i, j, a, b, c] : expected) across += (a || b || c) ? 1 : 0;
  BOOST_TEST(across > 50u);  // pairs across the faces are really tested
  BOOST_TEST(found.size() == expected.size());
  BOOST_TEST((found == expected));
}

BOOST_AUTO_TEST_CASE(thread_count_does_not_change_the_list) {
  World a = random_spheres(false, 3000, 3), b = random_spheres(false, 3000, 3);
  omp_set_num_threads(1);
  a.rebuild_pairs();
  omp_set_num_threads(2);
  b.rebuild_pairs();
  BOOST_TEST(a.pairs.i == b.pairs.i);
  BOOST_TEST(a.pairs.j == b.pairs.j);
}

BOOST_AUTO_TEST_CASE(cell_order_lists_the_same_pairs_and_keeps_their_history_when_the_order_changes) {
  World w = random_spheres(true, 1500, 5);
  w.spatial_pair_order_from = 1;
  w.pairs.history_stride = 2;
  w.rebuild_pairs();
  BOOST_TEST((listed(w) == brute_force(w)));
  // Grouped in space: consecutive particles of the list (its i's) lie close, where in index order (the spheres
  // were placed at random) they are as far apart as any two.
  const auto& P = w.particles;
  double step = 0;
  size_t steps = 0;
  for (size_t k = 1; k < w.pairs.size(); ++k)
    if (w.pairs.i[k] != w.pairs.i[k - 1]) step += (P.pos[w.pairs.i[k]] - P.pos[w.pairs.i[k - 1]]).norm(), ++steps;
  const double mean_step = step / double(steps), diagonal = w.box.length().norm();
  BOOST_TEST_MESSAGE("mean distance between consecutive particles of the list: " << mean_step / diagonal
                                                                                 << " of the box's diagonal");
  BOOST_TEST(mean_step < 0.15 * diagonal);  // at random, about 0.38 of a cube's diagonal

  // Every pair a history of its own (its i and j), active; every seventh bonded.
  std::map<std::pair<int32_t, int32_t>, bool> bonded;
  for (size_t k = 0; k < w.pairs.size(); ++k) {
    w.pairs.hist(k)[0] = w.pairs.i[k], w.pairs.hist(k)[1] = w.pairs.j[k];
    w.pairs.flags[k] = kActive | (k % 7 == 0 ? kBonded : 0);
    bonded[{w.pairs.i[k], w.pairs.j[k]}] = k % 7 == 0;
  }
  // The whole box shifted by a third of its length along x (periodic: the same pairs, other cells and so another
  // order of the particles), and one bonded pair pulled apart beyond the skin.
  const int32_t first_i = w.pairs.i[0];
  for (auto& x : w.particles.pos) x[0] += w.box.length()[0] / 3;
  size_t pulled = 0;
  while (!(w.pairs.flags[pulled] & kBonded) || w.pairs.j[pulled] < 0) ++pulled;
  const int32_t bi = w.pairs.i[pulled], bj = w.pairs.j[pulled];
  w.particles.pos[size_t(bj)] = w.particles.pos[size_t(bi)] + Vec3(0, 0, 1.5e-3);
  w.rebuild_pairs();
  BOOST_TEST(w.pairs.i[0] != first_i);  // the list starts elsewhere: the particles' order changed
  size_t kept = 0, bonds = 0;
  for (size_t k = 0; k < w.pairs.size(); ++k) {
    const auto it = bonded.find({w.pairs.i[k], w.pairs.j[k]});
    if (it == bonded.end()) continue;  // a new pair (the pulled sphere's new neighbours)
    ++kept;
    bonds += it->second;
    BOOST_TEST(w.pairs.hist(k)[0] == double(w.pairs.i[k]));
    BOOST_TEST(w.pairs.hist(k)[1] == double(w.pairs.j[k]));
    BOOST_TEST(bool(w.pairs.flags[k] & kBonded) == it->second);
  }
  size_t bonded_before = 0, pulled_apart = 0;
  for (const auto& [ij, b] : bonded) {
    bonded_before += b;
    pulled_apart += !b && (ij.first == bj || ij.second == bj);  // unbonded pairs of the pulled sphere: gone
  }
  BOOST_TEST(bonds == bonded_before);  // every bond kept, the pulled one beyond the skin too
  BOOST_TEST(kept == bonded.size() - pulled_apart);
}
