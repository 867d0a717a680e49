// The broad phase (World::rebuild_pairs) finds exactly the pairs a brute-force search finds: every pair of spheres
// closer than r_i + r_j + skin, with the periodic image that brings them closest, and nothing else.
//  - open box: spheres of radii 0.05-1 mm (a 20:1 spread, as clump members beside mortar spheres), plus one sphere
//    far away, so that the grid (at most 1024 cells a side) clamps what lies beyond it;
//  - open box with spheres flung metres away along all three axes (the grid must not grow to 1024^3 cells);
//  - periodic box: the same spread, the pairs across every face, edge and corner;
//  - two threads and one give the same list.
#define BOOST_TEST_MODULE broad_phase
#include <boost/test/unit_test.hpp>
#include <creepdem/world.hpp>
#include <omp.h>

#include <cmath>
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
