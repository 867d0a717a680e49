// A multigrid hierarchy refreshed from a changed matrix (AmgPreconditioner::refresh, core/src): the interpolations
// of hypre's set-up kept, every level's matrix recomputed from the new K. Checked on a grid of six-unknown bodies
// with one loaded wall, like the quasi-static solver's K: refreshing from the same K changes nothing, from 2 K
// halves the cycle's answer (a kept hierarchy would not), and after the stiffnesses change the refreshed
// hierarchy preconditions conjugate gradients about as well as a new set-up. Also: the finest level's matrix, which
// the set-up writes into hypre's arrays itself, is what hypre's own assembly makes of K, to the bit.
#define BOOST_TEST_MODULE amg_refresh
#include <boost/test/included/unit_test.hpp>

#include "../core/src/amg_preconditioner.hpp"
#include "cg_iterations.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <random>
#include <vector>

namespace {
using creepdem::AmgPreconditioner;
using creepdem::AmgSmoother;
constexpr int kSide = 10;  // kSide^3 bodies
constexpr int kBodies = kSide * kSide * kSide;
constexpr int kRows = 6 * kBodies + 1;  // and one wall, last

// Neighbouring bodies coupled by a 6 x 6 stiffness block k * C (C symmetric positive definite, the same for all),
// each k drawn from [1 / spread, spread]; the wall coupled to the top layer's vertical translation.
Eigen::SparseMatrix<double> stiffness(double spread, unsigned seed) {
  Eigen::Matrix<double, 6, 6> C = Eigen::Matrix<double, 6, 6>::Identity() * 2.0;
  for (int a = 0; a + 1 < 6; ++a) C(a, a + 1) = C(a + 1, a) = -0.5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> exponent(-1, 1);
  std::vector<Eigen::Triplet<double>> t;
  const auto couple = [&](int i, int j, double k) {
    for (int a = 0; a < 6; ++a)
      for (int b = 0; b < 6; ++b) {
        t.emplace_back(6 * i + a, 6 * i + b, k * C(a, b)), t.emplace_back(6 * j + a, 6 * j + b, k * C(a, b));
        t.emplace_back(6 * i + a, 6 * j + b, -k * C(a, b)), t.emplace_back(6 * j + a, 6 * i + b, -k * C(a, b));
      }
  };
  const auto id = [](int x, int y, int z) { return x + kSide * (y + kSide * z); };
  for (int z = 0; z < kSide; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) {
        const int c[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          if (c[a] + 1 == kSide) continue;
          int n[3] = {x, y, z};
          ++n[a];
          couple(id(x, y, z), id(n[0], n[1], n[2]), std::pow(spread, exponent(rng)));
        }
        // The bottom layer held (so K is positive definite), the top layer pressed by the wall.
        if (z == 0)
          for (int a = 0; a < 6; ++a) t.emplace_back(6 * id(x, y, z) + a, 6 * id(x, y, z) + a, 1.0);
        if (z + 1 == kSide) {
          const int u = 6 * id(x, y, z) + 2, w = kRows - 1;
          t.emplace_back(u, u, 1.0), t.emplace_back(w, w, 1.0), t.emplace_back(u, w, -1.0), t.emplace_back(w, u, -1.0);
        }
      }
  Eigen::SparseMatrix<double> K(kRows, kRows);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

Eigen::VectorXd load() {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(kRows);
  f[kRows - 1] = -1.0;
  for (int i = 0; i < kRows - 1; i += 7) f[i] = 1e-3 * std::sin(double(i));
  return f;
}

// Iterations of conjugate gradients on K q = f to a relative residual of 1e-8, one cycle per iteration.
int iterations(const Eigen::SparseMatrix<double>& K, const Eigen::VectorXd& f, const AmgPreconditioner& mg) {
  return test_cg::cg_iterations(K, f, [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { mg.apply(r, z); });
}

Eigen::VectorXd cycle(const AmgPreconditioner& mg, const Eigen::VectorXd& r) {
  Eigen::VectorXd z;
  mg.apply(r, z);
  return z;
}
}  // namespace

BOOST_AUTO_TEST_CASE(refresh_needs_a_set_up_of_the_same_size_with_our_cycle) {
  if (!AmgPreconditioner::available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to check");
    return;
  }
  const Eigen::SparseMatrix<double> K = stiffness(2.0, 1);
  AmgPreconditioner mg;
  BOOST_TEST(!mg.refresh(K));
  mg.setup(K, 1, AmgSmoother::l1_gauss_seidel);
  BOOST_TEST(!mg.refresh(K));  // hypre's own cycle runs on hypre's matrices
  mg.setup(K, 1, AmgSmoother::chebyshev);
  BOOST_TEST(mg.refresh(K));
  BOOST_TEST(!mg.refresh(Eigen::SparseMatrix<double>(K.topLeftCorner(kRows - 1, kRows - 1))));
}

BOOST_AUTO_TEST_CASE(set_up_matrix_is_hypres_own_assembly_of_K) {
  if (!AmgPreconditioner::available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to check");
    return;
  }
  const Eigen::SparseMatrix<double> K = stiffness(2.0, 1);
  AmgPreconditioner mg;
  BOOST_TEST(!mg.matches_hypre_assembly(K));  // no set-up yet
  mg.setup(K, 1, AmgSmoother::chebyshev);
  BOOST_TEST(mg.matches_hypre_assembly(K));
  // The check can fail: one entry off by a rounding step is another matrix.
  Eigen::SparseMatrix<double> other = K;
  other.valuePtr()[other.nonZeros() / 2] = std::nextafter(other.valuePtr()[other.nonZeros() / 2], 0.0);
  BOOST_TEST(!mg.matches_hypre_assembly(other));
}

BOOST_AUTO_TEST_CASE(refreshed_hierarchy_is_that_of_the_new_matrix) {
  if (!AmgPreconditioner::available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to check");
    return;
  }
  const Eigen::SparseMatrix<double> K = stiffness(2.0, 1);
  const Eigen::VectorXd r = load();
  AmgPreconditioner mg;
  mg.setup(K, 1, AmgSmoother::chebyshev);
  const Eigen::VectorXd z = cycle(mg, r);
  // The same K: our Galerkin products are hypre's up to the order of the sums.
  BOOST_TEST_REQUIRE(mg.refresh(K));
  const double same = (cycle(mg, r) - z).norm() / z.norm();
  // 2 K: every level's matrix doubles (exactly, in binary), and so the cycle's answer halves; a hierarchy kept
  // without refreshing would give z again, off by half of it.
  BOOST_TEST_REQUIRE(mg.refresh(Eigen::SparseMatrix<double>(2.0 * K)));
  const double halved = (cycle(mg, r) - 0.5 * z).norm() / (0.5 * z).norm();
  BOOST_TEST_MESSAGE("refreshed from K: " << same << "; from 2 K: " << halved << " (relative to the expected answer)");
  BOOST_TEST(same < 1e-10);
  BOOST_TEST(halved < 1e-10);
}

BOOST_AUTO_TEST_CASE(refreshed_hierarchy_preconditions_a_changed_matrix_like_a_new_set_up) {
  if (!AmgPreconditioner::available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to check");
    return;
  }
  const Eigen::SparseMatrix<double> before = stiffness(3.0, 1), after = stiffness(3.0, 2);  // new stiffnesses
  const Eigen::VectorXd f = load();
  AmgPreconditioner kept, refreshed, fresh;
  kept.setup(before, 1, AmgSmoother::chebyshev);
  refreshed.setup(before, 1, AmgSmoother::chebyshev);
  BOOST_TEST_REQUIRE(refreshed.refresh(after));
  fresh.setup(after, 1, AmgSmoother::chebyshev);
  const int n_kept = iterations(after, f, kept), n_refreshed = iterations(after, f, refreshed);
  const int n_fresh = iterations(after, f, fresh);
  BOOST_TEST_MESSAGE("iterations to 1e-8 on the changed K: kept " << n_kept << ", refreshed " << n_refreshed
                                                                  << ", new set-up " << n_fresh);
  BOOST_TEST(n_fresh < 2000);  // converged
  BOOST_TEST(n_refreshed <= 1.25 * n_fresh + 2);
  BOOST_TEST(n_refreshed < n_kept);
}
