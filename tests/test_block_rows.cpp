// The multigrid cycle's finest-level matrix in 6 x 6 blocks (core/src/block_rows.hpp): its products must be
// the compressed-row matrix's to single precision (the blocks' values are stored in it), the walls' rows and
// columns included, whatever order a row lists its columns in, and the same to the bit at one thread and two.
#define BOOST_TEST_MODULE block_rows
#include <boost/test/included/unit_test.hpp>

#include "../core/src/block_rows.hpp"

#include <Eigen/SparseCore>
#include <omp.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <vector>

using namespace creepdem;

namespace {
constexpr int kBodies = 30, kWalls = 2, kRows = 6 * kBodies + kWalls;
using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// A random symmetric matrix of whole 6 x 6 blocks between random bodies (some blocks with only part of their
// entries), walls' rows and columns against a few bodies; each row's columns then shuffled (hypre lists a
// row's diagonal first).
struct Shuffled {
  std::vector<int> outer, inner;
  std::vector<double> value;
  RowMatrix A;
};
Shuffled random_matrix() {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::uniform_int_distribution<int> body(0, kBodies - 1);
  std::vector<Eigen::Triplet<double>> t;
  const auto block = [&](int a, int b, bool partial) {
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        if (!partial || (r + c) % 3 == 0) {
          const double v = u(rng);
          t.emplace_back(6 * a + r, 6 * b + c, v);
          if (a != b) t.emplace_back(6 * b + c, 6 * a + r, v);
        }
  };
  for (int b = 0; b < kBodies; ++b) block(b, b, false);
  for (int k = 0; k < 80; ++k) {
    const int a = body(rng), b = body(rng);
    if (a != b) block(a, b, k % 5 == 0);
  }
  for (int w = 0; w < kWalls; ++w) {
    t.emplace_back(6 * kBodies + w, 6 * kBodies + w, 5.0);
    for (int k = 0; k < 4; ++k) {
      const int b = body(rng), d = k % 6;
      const double v = u(rng);
      t.emplace_back(6 * kBodies + w, 6 * b + d, v), t.emplace_back(6 * b + d, 6 * kBodies + w, v);
    }
  }
  Shuffled s;
  s.A.resize(kRows, kRows);
  s.A.setFromTriplets(t.begin(), t.end());
  s.outer.assign(s.A.outerIndexPtr(), s.A.outerIndexPtr() + kRows + 1);
  for (int i = 0; i < kRows; ++i) {
    std::vector<int> order(size_t(s.outer[i + 1] - s.outer[i]));
    for (size_t k = 0; k < order.size(); ++k) order[k] = s.outer[i] + int(k);
    std::shuffle(order.begin(), order.end(), rng);
    for (const int k : order) s.inner.push_back(s.A.innerIndexPtr()[k]), s.value.push_back(s.A.valuePtr()[k]);
  }
  return s;
}

Eigen::VectorXd random_vector(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd x(kRows);
  for (int i = 0; i < kRows; ++i) x[i] = u(rng);
  return x;
}
}  // namespace

BOOST_AUTO_TEST_CASE(products_are_the_matrix_products_to_single_precision) {
  const Shuffled s = random_matrix();
  BlockRows B;
  B.build(kRows, s.outer.data(), s.inner.data(), s.value.data(), kBodies);
  const Eigen::VectorXd x = random_vector(1), b = random_vector(2);
  Eigen::VectorXd y, r;
  B.times<false>(nullptr, x, y);
  B.times<true>(&b, x, r);
  const Eigen::VectorXd exact = s.A * x;
  // Each product sums ~40 terms of size 1, each entry rounded to single precision (relative 6e-8).
  BOOST_TEST((y - exact).cwiseAbs().maxCoeff() < 2e-6);
  BOOST_TEST((y - exact).cwiseAbs().maxCoeff() > 0.0);  // the values are single precision indeed
  BOOST_TEST((r - (b - exact)).cwiseAbs().maxCoeff() < 2e-6);
  // The walls' rows are double precision throughout: exact up to the order of the sums.
  for (int i = 6 * kBodies; i < kRows; ++i) BOOST_TEST(std::abs(y[i] - exact[i]) < 1e-13);
}

BOOST_AUTO_TEST_CASE(the_same_bits_at_one_thread_and_at_two) {
  const Shuffled s = random_matrix();
  const Eigen::VectorXd x = random_vector(3);
  const auto run = [&](int threads) {
    omp_set_num_threads(threads);
    BlockRows B;
    B.build(kRows, s.outer.data(), s.inner.data(), s.value.data(), kBodies);
    Eigen::VectorXd y;
    B.times<false>(nullptr, x, y);
    return y;
  };
  const Eigen::VectorXd one = run(1), two = run(2);
  BOOST_TEST(std::memcmp(one.data(), two.data(), sizeof(double) * kRows) == 0);
}
