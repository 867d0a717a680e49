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
// Internal to the engine (core/src), header-only so that a test can check it without hypre.
#pragma once
#include <Eigen/Core>
#include <Eigen/Dense>
#include <Eigen/SparseCore>
#include <cmath>
#include <vector>

namespace creepdem {

class ChebyshevVCycle {
 public:
  using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;
  using Map = Eigen::Map<const RowMatrix>;
  struct CsrView {  // a matrix owned by someone else (hypre), as compressed rows
    int rows = 0, cols = 0, nnz = 0;
    const int* outer = nullptr;
    const int* inner = nullptr;
    const double* value = nullptr;
    Map map() const { return Map(rows, cols, nnz, outer, inner, value); }
  };
  // levels[l] the matrix of level l; interpolation[l] from level l + 1 to l (hypre's P).
  void setup(const std::vector<CsrView>& levels, const std::vector<CsrView>& interpolation, int degree,
             double fraction) {
    A_ = levels, P_ = interpolation, degree_ = degree;
    const size_t L = A_.size();
    Pt_.assign(L > 0 ? L - 1 : 0, RowMatrix());
    for (size_t l = 0; l + 1 < L; ++l) Pt_[l] = RowMatrix(P_[l].map().transpose());
    inv_diag_.resize(L), lo_.resize(L), hi_.resize(L), b_.resize(L), x_.resize(L), r_.resize(L), d_.resize(L);
    for (size_t l = 0; l < L; ++l) {
      const CsrView& a = A_[l];
      inv_diag_[l].resize(a.rows);
#pragma omp parallel for schedule(static)
      for (int i = 0; i < a.rows; ++i) {
        double dii = 0;
        for (int k = a.outer[i]; k < a.outer[i + 1]; ++k)
          if (a.inner[k] == i) dii = a.value[k];
        inv_diag_[l][i] = dii > 0 ? 1.0 / dii : 0.0;
      }
      b_[l].setZero(a.rows), x_[l].setZero(a.rows), r_[l].setZero(a.rows), d_[l].setZero(a.rows);
      if (l + 1 < L) {
        // Largest eigenvalue of D^-1 A by power iterations (a lower bound, hence the margin).
        Eigen::VectorXd v = Eigen::VectorXd::Ones(a.rows), w(a.rows);
        for (int i = 0; i < a.rows; ++i) v[i] += 0.5 * std::sin(double(i));  // a fixed start, not an eigenvector
        double lambda = 1;
        for (int it = 0; it < 12; ++it) {
          w.noalias() = a.map() * v;
          w.array() *= inv_diag_[l].array();
          lambda = w.norm() / v.norm();
          v = w / w.norm();
        }
        hi_[l] = 1.1 * lambda, lo_[l] = fraction * hi_[l];
      }
    }
    const CsrView& c = A_.back();
    Eigen::MatrixXd dense = Eigen::MatrixXd(RowMatrix(c.map()));
    coarse_.compute(dense);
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
    // residual and its restriction
    r_[l] = b_[l];
    r_[l].noalias() -= A_[l].map() * x_[l];
    b_[l + 1].noalias() = Pt_[l] * r_[l];
    cycle(l + 1);
    x_[l].noalias() += P_[l].map() * x_[l + 1];
    smooth(l, false);
  }
  // Chebyshev iteration of degree_ on A x = b with D^-1 (x from zero when `from_zero`).
  void smooth(size_t l, bool from_zero) {
    const double theta = 0.5 * (hi_[l] + lo_[l]), delta = 0.5 * (hi_[l] - lo_[l]);
    const double sigma = theta / delta;
    double rho = 1 / sigma;
    Eigen::VectorXd &x = x_[l], &r = r_[l], &d = d_[l];
    const Eigen::VectorXd& inv = inv_diag_[l];
    const Eigen::Index n = x.size();
    r = b_[l];
    if (!from_zero) r.noalias() -= A_[l].map() * x;
#pragma omp parallel for schedule(static)
    for (Eigen::Index i = 0; i < n; ++i) {
      d[i] = inv[i] * r[i] / theta;
      x[i] = from_zero ? d[i] : x[i] + d[i];
    }
    for (int k = 1; k < degree_; ++k) {
      w_.resize(n);
      w_.noalias() = A_[l].map() * d;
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
  std::vector<Eigen::VectorXd> inv_diag_, b_, x_, r_, d_;
  std::vector<double> lo_, hi_;
  Eigen::VectorXd w_;
  Eigen::LDLT<Eigen::MatrixXd> coarse_;
  int degree_ = 2;
};

}  // namespace creepdem
