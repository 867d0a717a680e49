// The quasi-static solver's stiffness matrix K and force vector f, assembled body by body.
//
// Unknowns: six per body (translation, rotation), then one per loaded wall. A contact between bodies a and b
// adds 6 x 6 blocks at (a, a), (b, b), (a, b) and (b, a); one against a loaded wall adds 6 x 1 blocks at (a, wall)
// and (wall, a) and the wall's diagonal. K's pattern is therefore one of 6 x 6 blocks, laid out once per step from
// the contacts (layout); the active-set passes of the step change only which contacts count (assemble).
//
// Each body's six columns are summed by one thread from the contacts that touch it, in contact order, so K is the
// same to the bit at any thread count, and exactly symmetric: both halves of a cross block come from one product.
// (Before, 144 triplets a contact were sorted into K: at full fidelity ~65 million a pass, a quarter of the loading
// stage's time, serial.)
#pragma once
#include <creepdem/world.hpp>

#include <Eigen/Sparse>

#include <cstdint>
#include <vector>

namespace creepdem {

using Mat36 = Eigen::Matrix<double, 3, 6>;

// Displacement of the point at arm r of a body with generalised displacement (u, theta): u + theta x r.
inline Mat36 point_map(const Vec3& r) {
  Mat36 g;
  g.leftCols<3>().setIdentity();
  g.rightCols<3>() << 0, r.z(), -r.y(), -r.z(), 0, r.x(), r.y(), -r.x(), 0;
  return g;
}

// One linearised contact as K sees it. Side i feels the force F = f0 + kc (d_j - d_i) at the contact point, side
// j its opposite; d_s is the displacement of the contact point carried by side s's body.
struct ContactLink {
  int32_t body_i = -1, body_j = -1;  // body of each side; -1: none (a fixed sphere, a wall)
  int32_t wall = -1;                 // side j is this loaded wall (its unknown is the last ones' wall-th); else -1
  Vec3 arm_i = Vec3::Zero(), arm_j = Vec3::Zero();  // contact point from each side's body centre
  Vec3 wall_normal = Vec3::Zero();                  // the loaded wall's normal (when wall >= 0)
};

class StiffnessAssembly {
 public:
  // K's pattern for these contacts among `bodies` bodies and `walls` loaded walls. Every body gets its whole
  // diagonal block (a contactless one holds only the regularisation the caller adds there).
  void layout(int bodies, int walls, const std::vector<ContactLink>& links);
  // K = sum of weight[k] x contact k's blocks and f = their forces (f0[k] on side i, -f0[k] on side j), into
  // the pattern of layout(links): a contact with weight 0 (released) keeps its entries, at zero.
  void assemble(const std::vector<ContactLink>& links, const std::vector<Mat3>& kc, const std::vector<Vec3>& f0,
                const std::vector<double>& weight, Eigen::VectorXd& f);
  Eigen::SparseMatrix<double>& matrix() { return K_; }
  // Where unknown d's diagonal entry sits in matrix().valuePtr().
  int64_t diagonal_entry(int64_t d) const { return diagonal_[size_t(d)]; }

 private:
  template <class Fn>
  void for_each_body(int bodies, const std::vector<ContactLink>& links, const Fn& fn) const;
  void assemble_body(int32_t b, const std::vector<ContactLink>& links, const std::vector<Mat3>& kc,
                     const std::vector<Vec3>& f0, const std::vector<double>& weight, Eigen::VectorXd& f);
  void assemble_wall(int32_t l, const std::vector<ContactLink>& links, const std::vector<Mat3>& kc,
                     const std::vector<Vec3>& f0, const std::vector<double>& weight, Eigen::VectorXd& f);

  int bodies_ = 0, walls_ = 0;
  Eigen::SparseMatrix<double> K_;
  std::vector<int64_t> diagonal_;
  // The contacts on each body, as (contact << 1 | side) in contact order: touching_[touching_start_[b] ..).
  std::vector<int64_t> touching_start_;
  std::vector<int32_t> touching_;
  // For each of those: the block row (position in the body's column) of the other side's body, and of the wall.
  std::vector<int32_t> other_block_, wall_row_;
  std::vector<int32_t> self_block_;  // position of each body's own block in its columns
  // The contacts on each loaded wall in contact order, and the block row of each one's body in the wall's column.
  std::vector<int64_t> on_wall_start_;
  std::vector<int32_t> on_wall_, on_wall_block_;
};

}  // namespace creepdem
