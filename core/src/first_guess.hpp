// The first guess of an iterative solve of K q = f (K symmetric positive definite) from an earlier answer g:
// the multiple of g closest to the solution in K's energy norm, alpha g with alpha = (g . f) / (g . K g).
//
// Why not g itself, scaled by the ratio of the steps, kept only when its residual |f - K g| is below |f| (the rule
// before 2026-12-24): in a creep hold a main solve's answer is mostly the slow drift of loosely held bodies, whose
// soft modes are what conjugate gradients take longest to find; the last answer carries them, but its residual
// norm is often above |f| (K's stiff modes weigh most in it), so the rule threw it away and the solve started from
// zero. The energy norm is what conjugate gradients minimise, and in it alpha g is never further from the answer
// than zero is (|q - alpha g|_K^2 = |q|_K^2 - (g . f)^2 / (g . K g)). On creep_validation at full fidelity (two
// threads, two runs each, bench/README.md "twelfth run set"): 2,512 iterations instead of 3,076, the hold's main
// solves 18-28 iterations instead of 50-89, loading 281-285 s instead of 307-313 s, the curve within 0.03% of the
// old one from 3 s.
//
// Internal to the engine (core/src), header-only so that a test can check it without hypre.
#pragma once
#include <Eigen/Core>

#include <cmath>

namespace creepdem {

struct FirstGuess {
  Eigen::VectorXd q;        // the guess: alpha g, or zero
  double residual_norm;     // |f - K q|
  double alpha;             // 0 when g gives nothing (g . K g not positive, or not finite)
};

// Kg = K g, given by the caller (who has K in whatever form it multiplies fastest).
inline FirstGuess energy_scaled_guess(const Eigen::VectorXd& g, const Eigen::VectorXd& Kg, const Eigen::VectorXd& f) {
  const double gKg = g.dot(Kg), alpha = gKg > 0 ? g.dot(f) / gKg : 0.0;
  if (!std::isfinite(alpha) || alpha == 0) return {Eigen::VectorXd::Zero(f.size()), f.norm(), 0.0};
  return {alpha * g, (f - alpha * Kg).norm(), alpha};
}

}  // namespace creepdem
