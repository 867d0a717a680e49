// The multigrid solver's numbering of the bodies (core/src/body_order.hpp): a permutation that keeps each body's
// six unknowns together and the walls last, and that brings contacting bodies close together when the input
// numbering scatters them (as the mortar spheres of a specimen are).
#define BOOST_TEST_MODULE body_order
#include <boost/test/included/unit_test.hpp>

#include "../core/src/body_order.hpp"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <random>
#include <vector>

namespace {
constexpr int kSide = 8;                       // bodies on a kSide^3 lattice, each touching its six neighbours
constexpr int kLattice = kSide * kSide * kSide;
constexpr int kBodies = kLattice + 1;          // and one body touching nothing (a rattler)
constexpr int kWalls = 1;                      // one loaded wall, touching the top layer

struct Specimen {
  Eigen::SparseMatrix<double> K;
  std::vector<std::pair<int, int>> pairs;  // contacting bodies, in the shuffled numbering
};

// K's pattern of the lattice with its bodies numbered at random (fixed seed): a contact fills the four 6 x 6
// blocks of its two bodies, the wall's contacts a row and a column of six.
Specimen shuffled_lattice() {
  std::vector<int> label(kBodies);
  std::iota(label.begin(), label.end(), 0);
  std::mt19937 rng(7);
  std::shuffle(label.begin(), label.end(), rng);
  const auto at = [&](int x, int y, int z) { return label[size_t(x + kSide * (y + kSide * z))]; };
  Specimen s;
  for (int z = 0; z < kSide; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) {
        if (x + 1 < kSide) s.pairs.emplace_back(at(x, y, z), at(x + 1, y, z));
        if (y + 1 < kSide) s.pairs.emplace_back(at(x, y, z), at(x, y + 1, z));
        if (z + 1 < kSide) s.pairs.emplace_back(at(x, y, z), at(x, y, z + 1));
      }
  const int n = 6 * kBodies + kWalls;
  std::vector<Eigen::Triplet<double>> t;
  const auto block = [&](int r0, int c0, int rows, int cols) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) t.emplace_back(r0 + r, c0 + c, 1.0);
  };
  for (int b = 0; b < kBodies; ++b) block(6 * b, 6 * b, 6, 6);
  for (const auto& [i, j] : s.pairs) block(6 * i, 6 * j, 6, 6), block(6 * j, 6 * i, 6, 6);
  const int wall = 6 * kBodies;
  block(wall, wall, 1, 1);
  for (int y = 0; y < kSide; ++y)
    for (int x = 0; x < kSide; ++x) {
      const int b = at(x, y, kSide - 1);
      block(6 * b, wall, 6, 1), block(wall, 6 * b, 1, 6);
    }
  s.K.resize(n, n);
  s.K.setFromTriplets(t.begin(), t.end());
  return s;
}

// Largest distance, in bodies, between two contacting bodies once body b sits at position[b].
int bandwidth(const std::vector<std::pair<int, int>>& pairs, const std::vector<int>& position) {
  int widest = 0;
  for (const auto& [i, j] : pairs) widest = std::max(widest, std::abs(position[size_t(i)] - position[size_t(j)]));
  return widest;
}
}  // namespace

BOOST_AUTO_TEST_CASE(a_permutation_of_whole_bodies_with_the_walls_last) {
  const Specimen s = shuffled_lattice();
  const auto unknown =
      creepdem::reverse_cuthill_mckee_unknowns(s.K.outerIndexPtr(), s.K.innerIndexPtr(), s.K.rows(), kWalls);
  BOOST_TEST(unknown.size() == size_t(s.K.rows()));
  std::vector<int> sorted = unknown;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> all(sorted.size());
  std::iota(all.begin(), all.end(), 0);
  BOOST_TEST(sorted == all, "every unknown once");
  for (int p = 0; p < kBodies; ++p) {
    BOOST_TEST(unknown[size_t(6 * p)] % 6 == 0);
    for (int c = 1; c < 6; ++c) BOOST_TEST(unknown[size_t(6 * p + c)] == unknown[size_t(6 * p)] + c);
  }
  BOOST_TEST(unknown.back() == 6 * kBodies, "the wall's unknown stays last");
}

BOOST_AUTO_TEST_CASE(contacting_bodies_end_up_close) {
  const Specimen s = shuffled_lattice();
  const auto unknown =
      creepdem::reverse_cuthill_mckee_unknowns(s.K.outerIndexPtr(), s.K.innerIndexPtr(), s.K.rows(), kWalls);
  std::vector<int> identity(kBodies), position(kBodies);
  std::iota(identity.begin(), identity.end(), 0);
  for (int p = 0; p < kBodies; ++p) position[size_t(unknown[size_t(6 * p)] / 6)] = p;
  const int before = bandwidth(s.pairs, identity), after = bandwidth(s.pairs, position);
  BOOST_TEST_MESSAGE("bandwidth in bodies: " << before << " shuffled, " << after << " reordered");
  // Shuffled, neighbours lie anywhere among the 513 bodies (measured 491 apart at most). Reordered, two
  // neighbours lie in adjacent breadth-first levels, so at most two levels apart: a level of the 8^3 lattice (the
  // bodies at one lattice distance from the first) holds at most ~60 bodies (measured 55 apart at most).
  BOOST_TEST(before > 400);
  BOOST_TEST(after < 120);
}
