// Our multigrid cycle over a given hierarchy (core/src/chebyshev_vcycle.hpp), on a two-level hierarchy built here
// (no hypre needed): a symmetric positive operator, as conjugate gradients require, and a preconditioner that cuts
// their iterations several-fold against none; its finest level prepared first gives the same cycle.
#define BOOST_TEST_MODULE chebyshev_vcycle
#include <boost/test/included/unit_test.hpp>

#include "../core/src/chebyshev_vcycle.hpp"
#include "cg_iterations.hpp"

#include <cstring>
#include <random>
#include <tuple>
#include <vector>

namespace {
using RowMatrix = creepdem::ChebyshevVCycle::RowMatrix;
constexpr int kSide = 12;  // a kSide^3 grid, aggregated 2 x 2 x 2 onto the coarse level

// The 7-point Laplacian of the grid with fixed ends (symmetric positive definite), with unequal stiffnesses
// along x, y and z so that the smoothing has something to do.
RowMatrix fine_matrix() {
  const int n = kSide * kSide * kSide;
  const auto id = [](int x, int y, int z) { return x + kSide * (y + kSide * z); };
  std::vector<Eigen::Triplet<double>> t;
  const double k[3] = {1.0, 4.0, 0.25};
  for (int z = 0; z < kSide; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x) {
        const int i = id(x, y, z);
        const int c[3] = {x, y, z};
        double diag = 0;
        for (int a = 0; a < 3; ++a) {
          diag += 2 * k[a];
          int lo[3] = {x, y, z}, hi[3] = {x, y, z};
          lo[a] = c[a] - 1, hi[a] = c[a] + 1;
          if (c[a] > 0) t.emplace_back(i, id(lo[0], lo[1], lo[2]), -k[a]);
          if (c[a] + 1 < kSide) t.emplace_back(i, id(hi[0], hi[1], hi[2]), -k[a]);
        }
        t.emplace_back(i, i, diag);
      }
  RowMatrix A(n, n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

// Piecewise-constant interpolation from 2 x 2 x 2 aggregates.
RowMatrix aggregation() {
  const int half = kSide / 2;
  std::vector<Eigen::Triplet<double>> t;
  for (int z = 0; z < kSide; ++z)
    for (int y = 0; y < kSide; ++y)
      for (int x = 0; x < kSide; ++x)
        t.emplace_back(x + kSide * (y + kSide * z), x / 2 + half * (y / 2 + half * (z / 2)), 1.0);
  RowMatrix P(kSide * kSide * kSide, half * half * half);
  P.setFromTriplets(t.begin(), t.end());
  return P;
}

creepdem::ChebyshevVCycle::CsrView view(const RowMatrix& M) {
  creepdem::ChebyshevVCycle::CsrView v;
  v.rows = int(M.rows()), v.cols = int(M.cols()), v.nnz = int(M.nonZeros());
  v.outer = M.outerIndexPtr(), v.inner = M.innerIndexPtr(), v.value = M.valuePtr();
  return v;
}

struct Hierarchy {
  RowMatrix A = fine_matrix(), P = aggregation();
  RowMatrix Ac = RowMatrix(P.transpose() * A * P);
  creepdem::ChebyshevVCycle cycle;
  Hierarchy() {
    A.makeCompressed(), P.makeCompressed(), Ac.makeCompressed();
    cycle.setup({view(A), view(Ac)}, {view(P)}, 2, 0.3);
  }
};

Eigen::VectorXd random_vector(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = u(rng);
  return v;
}

using test_cg::cg_iterations;
}  // namespace

BOOST_AUTO_TEST_CASE(the_cycle_is_a_symmetric_positive_operator) {
  Hierarchy h;
  const int n = int(h.A.rows());
  const Eigen::VectorXd a = random_vector(n, 1), b = random_vector(n, 2);
  Eigen::VectorXd Ma, Mb;
  h.cycle.apply(a, Ma);
  h.cycle.apply(b, Mb);
  BOOST_TEST(std::abs(b.dot(Ma) - a.dot(Mb)) < 1e-10 * std::abs(b.dot(Ma)) + 1e-12);
  BOOST_TEST(a.dot(Ma) > 0);
  BOOST_TEST(b.dot(Mb) > 0);
  // A fixed operator: the same input twice gives the same output (no state carried between calls).
  Eigen::VectorXd again;
  h.cycle.apply(a, again);
  BOOST_TEST((again - Ma).norm() == 0.0);
}

BOOST_AUTO_TEST_CASE(the_cycle_preconditions_conjugate_gradients) {
  Hierarchy h;
  const Eigen::VectorXd f = random_vector(int(h.A.rows()), 3);
  const int plain = cg_iterations(h.A, f, [](const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = r; });
  const int cycled =
      cg_iterations(h.A, f, [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) { h.cycle.apply(r, z); });
  BOOST_TEST_MESSAGE("iterations to 1e-8: " << plain << " without, " << cycled << " with the cycle");
  BOOST_TEST(cycled < plain / 3);
}

// A level without stiffness (bodies without contacts: every entry zero) gives the power iterations nothing to
// grow; the cycle must still be a finite operator (here zero), not NaN from an empty Chebyshev interval.
BOOST_AUTO_TEST_CASE(a_level_without_stiffness_gives_a_finite_cycle) {
  RowMatrix A = fine_matrix(), P = aggregation();
  for (int k = 0; k < A.nonZeros(); ++k) A.valuePtr()[k] = 0.0;
  RowMatrix Ac = RowMatrix(P.transpose() * A * P);
  A.makeCompressed(), P.makeCompressed(), Ac.makeCompressed();
  creepdem::ChebyshevVCycle cycle;
  cycle.setup({view(A), view(Ac)}, {view(P)}, 2, 0.3);
  Eigen::VectorXd z;
  cycle.apply(random_vector(int(A.rows()), 4), z);
  BOOST_TEST(z.allFinite());
  BOOST_TEST(z.norm() == 0.0);
}

// A refreshed hierarchy sets its cycle up again (AmgPreconditioner::refresh), which rebuilds the finest level's
// blocks in the buffers it has (fresh ones cost ~0.5 s of page faults at full fidelity): whatever it held before
// (more blocks, fewer, none), a cycle set up again is the fresh one, to the bit.
BOOST_AUTO_TEST_CASE(a_cycle_set_up_again_in_its_buffers_is_a_fresh_one) {
  RowMatrix A = fine_matrix(), P = aggregation();
  RowMatrix Ac = RowMatrix(P.transpose() * A * P);
  // Only the 6 x 6 blocks on the diagonal of A, halved: fewer blocks.
  RowMatrix D = A;
  D.prune([](Eigen::Index i, Eigen::Index j, double) { return i / 6 == j / 6; });
  D *= 0.5;
  RowMatrix Dc = RowMatrix(P.transpose() * D * P);
  for (RowMatrix* m : {&A, &P, &Ac, &D, &Dc}) m->makeCompressed();
  const int bodies = kSide * kSide * kSide / 6;
  const Eigen::VectorXd r = random_vector(int(A.rows()), 11);
  const auto apply = [&](creepdem::ChebyshevVCycle& cycle) {
    Eigen::VectorXd z;
    cycle.apply(r, z);
    return z;
  };
  const auto same = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * size_t(a.size())) == 0;
  };
  for (const auto& [fine, coarse, other, other_coarse] :
       {std::tuple{&A, &Ac, &D, &Dc}, std::tuple{&D, &Dc, &A, &Ac}}) {
    creepdem::ChebyshevVCycle fresh;
    fresh.setup({view(*fine), view(*coarse)}, {view(P)}, 2, 0.3, bodies);
    const Eigen::VectorXd expected = apply(fresh);
    BOOST_TEST(expected.norm() > 0);
    for (int before_bodies : {bodies, 0}) {
      creepdem::ChebyshevVCycle again;
      again.setup({view(*other), view(*other_coarse)}, {view(P)}, 2, 0.3, before_bodies);
      const Eigen::VectorXd before = apply(again);
      again.setup_finest(view(*fine), bodies);
      again.setup({view(*fine), view(*coarse)}, {view(P)}, 2, 0.3, bodies);
      BOOST_TEST(same(apply(again), expected), "set up before with " << before_bodies << " bodies");
      BOOST_TEST(!same(before, expected));  // (the matrices differ: so does the cycle)
    }
  }
}

// The finest level prepared first (setup_finest, which AmgPreconditioner runs beside hypre's set-up) gives the
// cycle that setup alone gives, to the bit, with blocks and without; prepared for other arrays or another body
// count, it is not kept.
BOOST_AUTO_TEST_CASE(the_finest_level_prepared_first_gives_the_same_cycle) {
  RowMatrix A = fine_matrix(), P = aggregation();
  RowMatrix Ac = RowMatrix(P.transpose() * A * P);
  RowMatrix other = 3.0 * A;
  A.makeCompressed(), P.makeCompressed(), Ac.makeCompressed(), other.makeCompressed();
  const Eigen::VectorXd r = random_vector(int(A.rows()), 5);
  const auto cycle_of = [&](int bodies, const RowMatrix* prepared, int prepared_bodies) {
    creepdem::ChebyshevVCycle cycle;
    if (prepared) cycle.setup_finest(view(*prepared), prepared_bodies);
    cycle.setup({view(A), view(Ac)}, {view(P)}, 2, 0.3, bodies);
    Eigen::VectorXd z;
    cycle.apply(r, z);
    return z;
  };
  const auto same = [](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * size_t(a.size())) == 0;
  };
  const int bodies = kSide * kSide * kSide / 6;
  for (int b : {0, bodies}) {
    const Eigen::VectorXd alone = cycle_of(b, nullptr, 0);
    BOOST_TEST(alone.norm() > 0);
    BOOST_TEST(same(cycle_of(b, &A, b), alone), "prepared, " << b << " bodies");
    BOOST_TEST(same(cycle_of(b, &other, b), alone), "prepared for other arrays, " << b << " bodies");
    BOOST_TEST(same(cycle_of(b, &A, b == 0 ? bodies : 0), alone), "prepared for other bodies, " << b << " bodies");
  }
}
