// Sparse products in compressed rows (core/src/sparse_product.hpp), which refresh a multigrid hierarchy from a
// changed matrix: X Y, X^T and P^T A P against Eigen's own products on random matrices, with columns sorted
// within each row, and the same bits on one thread and on several.
#define BOOST_TEST_MODULE sparse_product
#include <boost/test/included/unit_test.hpp>

#include "../core/src/sparse_product.hpp"

#include <Eigen/SparseCore>
#include <omp.h>

#include <random>
#include <vector>

namespace {
using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

// rows x cols with about `per_row` entries a row at random columns (some rows empty), values in [-1, 1].
RowMatrix random_matrix(int rows, int cols, int per_row, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> column(0, cols - 1), count(0, 2 * per_row);
  std::uniform_real_distribution<double> value(-1, 1);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < rows; ++i)
    for (int k = count(rng); k > 0; --k) t.emplace_back(i, column(rng), value(rng));
  RowMatrix m(rows, cols);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

creepdem::CsrRef ref(const RowMatrix& m) {
  return {int(m.rows()), int(m.cols()), int(m.nonZeros()), m.outerIndexPtr(), m.innerIndexPtr(), m.valuePtr()};
}

RowMatrix to_eigen(const creepdem::CsrMatrix& c) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < c.rows; ++i)
    for (int k = c.outer[size_t(i)]; k < c.outer[size_t(i) + 1]; ++k)
      t.emplace_back(i, c.inner[size_t(k)], c.value[size_t(k)]);
  RowMatrix m(c.rows, c.cols);
  m.setFromTriplets(t.begin(), t.end());
  return m;
}

bool rows_sorted(const creepdem::CsrMatrix& c) {
  for (int i = 0; i < c.rows; ++i)
    for (int k = c.outer[size_t(i)] + 1; k < c.outer[size_t(i) + 1]; ++k)
      if (!(c.inner[size_t(k) - 1] < c.inner[size_t(k)])) return false;
  return true;
}

// ||A - B|| / ||B|| entry by entry (both with the same pattern or not).
double relative_difference(const RowMatrix& a, const RowMatrix& b) { return (a - b).norm() / b.norm(); }
}  // namespace

BOOST_AUTO_TEST_CASE(product_matches_eigen_and_sorts_each_row) {
  const RowMatrix x = random_matrix(700, 300, 6, 1), y = random_matrix(300, 500, 4, 2);
  const creepdem::CsrMatrix c = creepdem::multiply(ref(x), ref(y));
  const RowMatrix expected = (x * y).pruned(0.0, 0.0);
  BOOST_TEST(c.rows == 700);
  BOOST_TEST(c.cols == 500);
  BOOST_TEST(rows_sorted(c));
  // Every structurally nonzero entry of the product is there (no cancellation at random values), once.
  BOOST_TEST(c.nonzeros() == int(expected.nonZeros()));
  BOOST_TEST(relative_difference(to_eigen(c), expected) < 1e-14);
}

BOOST_AUTO_TEST_CASE(transpose_matches_eigen) {
  const RowMatrix x = random_matrix(400, 250, 5, 3);
  const creepdem::CsrMatrix t = creepdem::transpose(ref(x));
  const RowMatrix expected = RowMatrix(x.transpose());
  BOOST_TEST(t.rows == 250);
  BOOST_TEST(t.cols == 400);
  BOOST_TEST(rows_sorted(t));
  BOOST_TEST(t.nonzeros() == int(x.nonZeros()));
  BOOST_TEST(relative_difference(to_eigen(t), expected) == 0.0);
}

// A symmetric A and a tall P: P^T A P is symmetric and equals Eigen's triple product.
BOOST_AUTO_TEST_CASE(galerkin_product_matches_eigen_and_stays_symmetric) {
  const RowMatrix b = random_matrix(600, 600, 5, 4);
  const RowMatrix a = RowMatrix(b + RowMatrix(b.transpose()));
  const RowMatrix p = random_matrix(600, 90, 2, 5);
  const creepdem::CsrMatrix pt = creepdem::transpose(ref(p));
  const creepdem::CsrMatrix c = creepdem::galerkin_product(ref(a), ref(p), pt.ref());
  const RowMatrix expected = RowMatrix(p.transpose()) * a * p;
  const RowMatrix ours = to_eigen(c);
  BOOST_TEST(c.rows == 90);
  BOOST_TEST(c.cols == 90);
  BOOST_TEST(relative_difference(ours, expected) < 1e-13);
  BOOST_TEST(relative_difference(ours, RowMatrix(ours.transpose())) < 1e-14);
}

// Each row is summed by one thread in the inputs' order: the same bits on 1 and 3 threads.
BOOST_AUTO_TEST_CASE(product_is_the_same_on_any_thread_count) {
  const RowMatrix x = random_matrix(5000, 2000, 8, 6), y = random_matrix(2000, 3000, 6, 7);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const creepdem::CsrMatrix one = creepdem::multiply(ref(x), ref(y));
  omp_set_num_threads(3);
  const creepdem::CsrMatrix three = creepdem::multiply(ref(x), ref(y));
  omp_set_num_threads(threads);
  BOOST_TEST(one.outer == three.outer);
  BOOST_TEST(one.inner == three.inner);
  BOOST_TEST(one.value == three.value);
}

// The Galerkin product sums each coarse row on one thread, in the inputs' order: the same bits on 1 and 3 threads.
BOOST_AUTO_TEST_CASE(galerkin_product_is_the_same_on_any_thread_count) {
  const RowMatrix b = random_matrix(4000, 4000, 6, 8);
  const RowMatrix a = RowMatrix(b + RowMatrix(b.transpose()));
  const RowMatrix p = random_matrix(4000, 500, 1, 9);
  const creepdem::CsrMatrix pt = creepdem::transpose(ref(p));
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  const creepdem::CsrMatrix one = creepdem::galerkin_product(ref(a), ref(p), pt.ref());
  omp_set_num_threads(3);
  const creepdem::CsrMatrix three = creepdem::galerkin_product(ref(a), ref(p), pt.ref());
  omp_set_num_threads(threads);
  BOOST_TEST(one.nonzeros() > 0);
  BOOST_TEST(one.outer == three.outer);
  BOOST_TEST(one.inner == three.inner);
  BOOST_TEST(one.value == three.value);
  BOOST_TEST(rows_sorted(one));
}
