// A multigrid V-cycle over a hierarchy that hypre's BoomerAMG set up (its matrices and interpolations), smoothed
// by Chebyshev polynomials in D^-1 A and run by our code, so that its products with the matrices spread over the
// threads: Debian's hypre has no OpenMP, and its own cycle ran on one core while the other idled.
//
// Each level: Chebyshev smoothing from zero, the residual restricted by P^T, the cycle of the level below, its
// answer interpolated by P, the same smoothing again; the coarsest level solved exactly (a few rows). The same
// polynomial before and after makes the cycle a symmetric operator, as conjugate gradients require.
// The polynomial of degree `degree` damps the eigenvalues of D^-1 A in [fraction, 1.1] x its largest (estimated
// by power iterations; the margin because they approach it from below), as hypre's relax type 16 does in the
// symmetrically scaled matrix.
//
// The finest level, most of the cycle's work, is multiplied a 6 x 6 block at a time, its values in single
// precision (block_rows.hpp): a V-cycle only has to precondition (conjugate gradients check the residual in
// double), and it stays one fixed symmetric linear operator. On one full-fidelity K (two threads): 91 iterations
// to 1e-3 either way, 4.41-4.43 s against 5.83-5.93 s entry by entry (bench/README.md "Creep time to solution").
//
// Internal to the engine (core/src), header-only so that a test can check it without hypre.
#pragma once
#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/SparseCore>

#include "block_rows.hpp"
#include "sparse_product.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace creepdem {

class ChebyshevVCycle {
 public:
  using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  using CsrView = CsrRef;  // a matrix owned by someone else (hypre, a refresh), as compressed rows
  // levels[l] the matrix of level l; interpolation[l] from level l + 1 to l (hypre's P). With bodies > 0, the
  // finest level's first 6 x bodies rows and columns are 6 x 6 blocks (see block_rows.hpp).
  // (The finest level's part of it may be done first, by setup_finest.)
  void setup(const std::vector<CsrView>& levels, const std::vector<CsrView>& interpolation, int degree,
             double fraction, int bodies = 0) {
    const bool finest_ready = prepared_ && !levels.empty() && same_matrix(levels[0], A_[0]) &&
                              prepared_bodies_ == bodies;
    prepared_ = false;
    A_ = levels, P_ = interpolation, degree_ = degree;
    const size_t L = A_.size();
    if (!finest_ready) build_finest(L > 0 ? bodies : 0);

    Pt_.assign(L > 0 ? L - 1 : 0, RowMatrix());
    for (size_t l = 0; l + 1 < L; ++l) Pt_[l] = RowMatrix(P_[l].map().transpose());
    inv_diag_.resize(L), lo_.resize(L), hi_.resize(L), b_.resize(L), x_.resize(L), r_.resize(L), d_.resize(L);
    for (size_t l = 0; l < L; ++l) {
      const CsrView& a = A_[l];
      if (l > 0 || !finest_ready) inverse_diagonal(l);
      b_[l].setZero(a.rows), x_[l].setZero(a.rows), r_[l].setZero(a.rows), d_[l].setZero(a.rows);
      if (l + 1 < L) {
        const double lambda = l == 0 && finest_ready ? lambda_finest_ : largest_eigenvalue(l);
        hi_[l] = 1.1 * lambda, lo_[l] = fraction * hi_[l];
      }
    }
    const CsrView& c = A_.back();
    Eigen::MatrixXd dense = Eigen::MatrixXd(RowMatrix(c.map()));
    coarse_.compute(dense);
  }

  // The part of setup that needs only the finest level's matrix: its blocks, its inverse diagonal and the largest
  // eigenvalue of D^-1 A there (most of a set-up of ours), so that it can run while the coarser levels are being
  // made (AmgPreconditioner runs it on one thread beside hypre's set-up, which runs on one core). A setup with
  // the same finest matrix (the same arrays) and bodies then keeps it: the same numbers as doing it there.
  void setup_finest(const CsrView& finest, int bodies) {
    A_.assign(1, finest);
    build_finest(bodies);
    inv_diag_.resize(1);
    inverse_diagonal(0);
    lambda_finest_ = largest_eigenvalue(0);
    prepared_ = true, prepared_bodies_ = bodies;
  }

  // z = the V-cycle applied to r (from zero: a fixed symmetric linear operator).
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    b_[0] = r;
    cycle(0);
    z = x_[0];
  }

 private:
  void cycle(size_t l) {
    if (l + 1 == A_.size()) {
      x_[l] = coarse_.solve(b_[l]);
      return;
    }
    smooth(l, true);
    residual(l, b_[l], x_[l], r_[l]);  // and its restriction
    b_[l + 1].noalias() = Pt_[l] * r_[l];
    cycle(l + 1);
    x_[l].noalias() += P_[l].map() * x_[l + 1];
    smooth(l, false);
  }
  // The finest level A_[0] in 6 x 6 blocks when it is made of bodies (bodies > 0), else no blocks. Rebuilt in the
  // blocks' buffers of the last setup (a refresh sets the same cycle up again): 167 MB of fresh blocks at full
  // fidelity cost 0.42-0.64 s of their pages' first faults, the build itself 0.18-0.23 s.
  void build_finest(int bodies) {
    if (bodies > 0) finest_.build(A_[0].rows, A_[0].outer, A_[0].inner, A_[0].value, bodies);
    else finest_.clear();
  }
  static bool same_matrix(const CsrView& a, const CsrView& b) {
    return a.rows == b.rows && a.nnz == b.nnz && a.outer == b.outer && a.inner == b.inner && a.value == b.value;
  }
  void inverse_diagonal(size_t l) {
    const CsrView& a = A_[l];
    inv_diag_[l].resize(a.rows);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < a.rows; ++i) {
      double dii = 0;
      for (int k = a.outer[i]; k < a.outer[i + 1]; ++k)
        if (a.inner[k] == i) dii = a.value[k];
      inv_diag_[l][i] = dii > 0 ? 1.0 / dii : 0.0;
    }
  }
  // Largest eigenvalue of D^-1 A_l by power iterations (a lower bound: hence the caller's margin). Should they
  // give no positive finite number (the start has no part along the image of D^-1 A_l: a level without
  // stiffness), Gershgorin's bound, max_i sum_j |a_ij| / a_ii, which no eigenvalue exceeds; and 1 where that is
  // zero too (every row's D^-1 is then 0, and so is the smoothing): the Chebyshev interval must not be empty.
  double largest_eigenvalue(size_t l) {
    const CsrView& a = A_[l];
    Eigen::VectorXd v = Eigen::VectorXd::Ones(a.rows), w(a.rows);
    for (int i = 0; i < a.rows; ++i) v[i] += 0.5 * std::sin(double(i));  // a fixed start, not an eigenvector
    double lambda = 1;
    for (int it = 0; it < 12; ++it) {
      product(l, v, w);
      w.array() *= inv_diag_[l].array();
      const double length = w.norm();
      lambda = length / v.norm();
      if (!(length > 0) || !std::isfinite(length)) break;
      v = w / length;
    }
    if (lambda > 0 && std::isfinite(lambda)) return lambda;
    double bound = 0;
    for (int i = 0; i < a.rows; ++i) {
      double row = 0;
      for (int k = a.outer[i]; k < a.outer[i + 1]; ++k) row += std::abs(a.value[k]);
      bound = std::max(bound, row * inv_diag_[l][i]);
    }
    return bound > 0 && std::isfinite(bound) ? bound : 1.0;
  }
  // y = A_l x, r = b - A_l x, rows split among the threads.
  template <bool kResidual>
  void rows_times(size_t l, const Eigen::VectorXd* b, const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
    if (l == 0 && !finest_.empty()) return finest_.times<kResidual>(b, x, y);
    const CsrView& a = A_[l];
    y.resize(a.rows);
#pragma omp parallel for schedule(static)
    for (int i = 0; i < a.rows; ++i) {
      const double row = add_row_times(0.0, a.outer, a.inner, a.value, x.data(), i);
      y[i] = kResidual ? (*b)[i] - row : row;
    }
  }
  void product(size_t l, const Eigen::VectorXd& x, Eigen::VectorXd& y) const { rows_times<false>(l, nullptr, x, y); }
  void residual(size_t l, const Eigen::VectorXd& b, const Eigen::VectorXd& x, Eigen::VectorXd& r) const {
    rows_times<true>(l, &b, x, r);
  }
  // Chebyshev iteration of degree_ on A x = b with D^-1 (x from zero when `from_zero`).
  void smooth(size_t l, bool from_zero) {
    const double theta = 0.5 * (hi_[l] + lo_[l]), delta = 0.5 * (hi_[l] - lo_[l]);
    const double sigma = theta / delta;
    double rho = 1 / sigma;
    Eigen::VectorXd &x = x_[l], &r = r_[l], &d = d_[l];
    const Eigen::VectorXd& inv = inv_diag_[l];
    const Eigen::Index n = x.size();
    if (from_zero) r = b_[l];
    else residual(l, b_[l], x, r);
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      d[i] = inv[i] * r[i] / theta;
      x[i] = from_zero ? d[i] : x[i] + d[i];
    }
    for (int k = 1; k < degree_; ++k) {
      product(l, d, w_);
      const double rho_next = 1 / (2 * sigma - rho);
      const double c1 = rho_next * rho, c2 = 2 * rho_next / delta;
#pragma omp parallel for schedule(static)
      for (Eigen::Index i = 0; i < n; ++i) {
        r[i] -= w_[i];
        d[i] = c1 * d[i] + c2 * inv[i] * r[i];
        x[i] += d[i];
      }
      rho = rho_next;
    }
  }
  std::vector<CsrView> A_, P_;
  std::vector<RowMatrix> Pt_;
  BlockRows finest_;  // the finest level in blocks, when setup was told its bodies
  std::vector<Eigen::VectorXd> inv_diag_, b_, x_, r_, d_;
  std::vector<double> lo_, hi_;
  Eigen::VectorXd w_;
  Eigen::LDLT<Eigen::MatrixXd> coarse_;
  int degree_ = 2;
  bool prepared_ = false;  // setup_finest has run for A_[0] (and prepared_bodies_), setup not yet
  int prepared_bodies_ = 0;
  double lambda_finest_ = 0;
};

}  // namespace creepdem
