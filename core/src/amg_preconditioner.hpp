// An algebraic multigrid V-cycle (hypre's BoomerAMG) as the preconditioner of the quasi-static solver's
// conjugate gradients on large specimens, where a sparse factorisation is too slow to redo.
//
// Why: on the full-fidelity creep_validation specimen (723,643 unknowns) a CHOLMOD factor takes 9.3 GB and
// 116-409 s, and the factor of an earlier step stops being a preconditioner as soon as unbonded contacts open
// and close (a refactorisation in nearly every step). A BoomerAMG set-up of the same K took 1.5 s and 39
// V-cycles reached a relative residual of 1e-5 in 14 s (2026-12-18, this machine; amg_preconditioner.cpp).
//
// Internal to the engine (core/src): only quasi_static.cpp uses it. Built only with hypre (and MPI, which
// hypre needs even on one process: each solver works on MPI_COMM_SELF, so sweeps over ranks are unaffected).
#pragma once
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include <memory>

namespace creepdem {

// The cycle: hypre's own, smoothed by l1-scaled symmetric Gauss-Seidel (relax type 8, on one core), or ours over
// hypre's hierarchy, smoothed by second-order Chebyshev polynomials (products with the matrices only, spread over
// the threads: chebyshev_vcycle.hpp; hypre's own cycle instead when its coarsest level has over 2,000 rows, too
// many to solve densely).
enum class AmgSmoother { l1_gauss_seidel, chebyshev };

class AmgPreconditioner {
 public:
  // False when the engine was built without hypre.
  static bool available();
  AmgPreconditioner();
  ~AmgPreconditioner();
  AmgPreconditioner(const AmgPreconditioner&) = delete;
  AmgPreconditioner& operator=(const AmgPreconditioner&) = delete;

  // Builds the multigrid hierarchy of K (symmetric, full storage). The last `walls` unknowns are loaded walls
  // (one each); all others come six per body (three translations, three rotations), which the coarsening treats
  // as six functions (hypre's "unknown" approach: translations couple to translations, rotations to rotations).
  // hypre gets the bodies renumbered so that contacting ones sit close in memory (body_order.hpp); apply takes
  // and returns vectors in K's own order.
  void setup(const Eigen::SparseMatrix<double>& K, Eigen::Index walls, AmgSmoother smoother);
  // Follows a changed K (the same unknowns) with the interpolations of the last set-up: every level's matrix
  // recomputed as the Galerkin product P^T A P on all the threads (sparse_product.hpp), the coarsening and the
  // interpolations kept. A fraction of a set-up's cost (hypre's coarsening and interpolation run on one core),
  // and the hierarchy's matrices are then those of K exactly. False (nothing done) without a set-up of K's size
  // with our own cycle (AmgSmoother::chebyshev over a hierarchy it could take).
  bool refresh(const Eigen::SparseMatrix<double>& K);
  // For the tests: whether the finest level's matrix, which setup writes into hypre's arrays itself, is what
  // hypre's own assembly (HYPRE_IJMatrixSetValues) makes of K (the same entries in the same order, to the bit).
  bool matches_hypre_assembly(const Eigen::SparseMatrix<double>& K) const;
  bool ready() const;
  Eigen::Index rows() const;
  // z = one V-cycle applied to r (an approximation of K^-1 r for the K of the last setup).
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace creepdem
