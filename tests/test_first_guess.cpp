// The multigrid solver's first guess (core/src/first_guess.hpp): the multiple of the last answer nearest the
// solution in K's energy norm. It recovers a proportional right-hand side exactly, is never further from the
// solution than zero in that norm, and keeps an answer whose residual norm is above |f| but which carries the soft
// modes, which the rule before it (keep the last answer only when |f - K g| < |f|) threw away.
#define BOOST_TEST_MODULE first_guess
#include <boost/test/included/unit_test.hpp>

#include "../core/src/first_guess.hpp"

#include <Eigen/Dense>

#include <cmath>
#include <initializer_list>
#include <random>

namespace {
// A random symmetric positive definite n x n matrix with eigenvalues spread over `decades` decades (stiff and soft
// modes, as a bonded specimen's K with loosely held bodies has).
Eigen::MatrixXd random_spd(int n, double decades, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(n, n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) a(r, c) = normal(rng);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a);
  const Eigen::MatrixXd q = qr.householderQ();
  Eigen::VectorXd eig(n);
  for (int k = 0; k < n; ++k) eig[k] = std::pow(10.0, decades * k / (n - 1));
  return q * eig.asDiagonal() * q.transpose();
}

double energy(const Eigen::MatrixXd& K, const Eigen::VectorXd& e) { return e.dot(K * e); }

Eigen::VectorXd vector_of(std::initializer_list<double> values) {
  Eigen::VectorXd v(Eigen::Index(values.size()));
  Eigen::Index k = 0;
  for (double x : values) v[k++] = x;
  return v;
}
}  // namespace

BOOST_AUTO_TEST_CASE(a_proportional_right_hand_side_is_solved_by_the_guess) {
  std::mt19937 rng(7);
  const Eigen::MatrixXd K = random_spd(40, 6, rng);
  std::normal_distribution<double> normal;
  Eigen::VectorXd f0(40);
  for (auto& x : f0) x = normal(rng);
  const Eigen::VectorXd g = K.ldlt().solve(f0), f = 3.0 * f0;
  const creepdem::FirstGuess guess = creepdem::energy_scaled_guess(g, K * g, f);
  BOOST_TEST(guess.alpha == 3.0, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(guess.residual_norm < 1e-8 * f.norm());
  BOOST_TEST((K * guess.q - f).norm() < 1e-8 * f.norm());
}

BOOST_AUTO_TEST_CASE(the_guess_is_never_further_from_the_solution_than_zero_in_the_energy_norm) {
  // Last answers of all kinds: the solution disturbed in a random direction by 10% to 300% of its energy norm.
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  int helped = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::MatrixXd K = random_spd(20, 3, rng);
    Eigen::VectorXd f(20), noise(20);
    for (auto& x : f) x = normal(rng);
    for (auto& x : noise) x = normal(rng);
    const Eigen::VectorXd q = K.ldlt().solve(f);
    const double disturbance = 0.1 * std::pow(30.0, trial / 59.0);
    const Eigen::VectorXd g = q + disturbance * std::sqrt(energy(K, q) / energy(K, noise)) * noise;
    const creepdem::FirstGuess guess = creepdem::energy_scaled_guess(g, K * g, f);
    const double from_zero = energy(K, q), from_guess = energy(K, q - guess.q);
    BOOST_TEST(from_guess <= from_zero * (1 + 1e-9));
    helped += from_guess < 0.5 * from_zero;
  }
  BOOST_TEST_MESSAGE("guesses at under half the energy-norm error of zero: " << helped << " of 60");
  BOOST_TEST(helped > 20);
}

BOOST_AUTO_TEST_CASE(a_last_answer_with_a_large_residual_but_the_soft_modes_is_kept) {
  // Two stiff modes (1e4) and two soft ones (1): the answer is the soft modes' drift; the last answer has it and a
  // small error in the stiff modes, whose residual is ten times |f|: the rule before threw it away and started
  // from zero.
  const Eigen::MatrixXd K = vector_of({1e4, 1e4, 1, 1}).asDiagonal();
  const Eigen::VectorXd f = vector_of({0, 0, 1, 1}), g = vector_of({1e-3, -1e-3, 1, 1});
  BOOST_TEST((f - K * g).norm() > 9 * f.norm());
  const creepdem::FirstGuess guess = creepdem::energy_scaled_guess(g, K * g, f);
  const Eigen::VectorXd q = K.ldlt().solve(f);
  BOOST_TEST(energy(K, q - guess.q) < 0.02 * energy(K, q));
}

BOOST_AUTO_TEST_CASE(no_last_answer_or_one_at_right_angles_gives_zero) {
  const Eigen::MatrixXd K = vector_of({2, 1, 1, 1}).asDiagonal();
  const Eigen::VectorXd f = vector_of({1, 0, 0, 0});
  for (const Eigen::VectorXd& g : {vector_of({0, 0, 0, 0}), vector_of({0, 1, 0, 0})}) {
    const creepdem::FirstGuess guess = creepdem::energy_scaled_guess(g, K * g, f);
    BOOST_TEST(guess.alpha == 0.0);
    BOOST_TEST(guess.q.norm() == 0.0);
    BOOST_TEST(guess.residual_norm == f.norm());
  }
}
