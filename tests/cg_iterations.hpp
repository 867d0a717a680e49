// Preconditioned conjugate gradients for tests of preconditioners: how many iterations a preconditioner needs.
#pragma once
#include <Eigen/Core>

namespace test_cg {

// Iterations of conjugate gradients on A q = f from zero to a relative residual of 1e-8 (at most 2000);
// precondition(r, z) sets z = M^-1 r.
template <class Matrix, class Precondition>
int cg_iterations(const Matrix& A, const Eigen::VectorXd& f, Precondition precondition) {
  Eigen::VectorXd q = Eigen::VectorXd::Zero(f.size()), r = f, z, p, Ap;
  precondition(r, z);
  p = z;
  double rz = r.dot(z);
  int it = 0;
  for (; it < 2000 && r.norm() > 1e-8 * f.norm(); ++it) {
    Ap = A * p;
    const double alpha = rz / p.dot(Ap);
    q += alpha * p, r -= alpha * Ap;
    precondition(r, z);
    const double next = r.dot(z);
    p = z + (next / rz) * p;
    rz = next;
  }
  return it;
}

}  // namespace test_cg
