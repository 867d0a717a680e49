#include "stiffness_assembly.hpp"

#include "counting_sort.hpp"

#include <algorithm>

namespace creepdem {

namespace {
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// The blocks of body b's columns, in row order: its neighbours' (b's own among them) and the loaded walls it
// touches, each sorted and listed once.
void blocks_of(int32_t b, const std::vector<ContactLink>& links, const int32_t* item, const int32_t* end,
               std::vector<int32_t>& bodies, std::vector<int32_t>& walls) {
  bodies.assign(1, b);
  walls.clear();
  for (; item < end; ++item) {
    const ContactLink& c = links[size_t(*item >> 1)];
    const int32_t other = (*item & 1) ? c.body_i : c.body_j;
    if (other >= 0) bodies.push_back(other);
    if (!(*item & 1) && c.wall >= 0) walls.push_back(c.wall);
  }
  std::sort(bodies.begin(), bodies.end());
  bodies.erase(std::unique(bodies.begin(), bodies.end()), bodies.end());
  std::sort(walls.begin(), walls.end());
  walls.erase(std::unique(walls.begin(), walls.end()), walls.end());
}

int32_t position(const std::vector<int32_t>& sorted, int32_t value) {
  return int32_t(std::lower_bound(sorted.begin(), sorted.end(), value) - sorted.begin());
}
}  // namespace

// fn(b, first, last, near, touched) for every body b, on every thread: its contacts touching_[first .. last)
// and the blocks of its columns (blocks_of).
template <class Fn>
void StiffnessAssembly::for_each_body(int bodies, const std::vector<ContactLink>& links, const Fn& fn) const {
#pragma omp parallel
  {
    std::vector<int32_t> near, touched;
#pragma omp for schedule(dynamic, 256)
    for (int32_t b = 0; b < bodies; ++b) {
      const int64_t first = touching_start_[size_t(b)], last = touching_start_[size_t(b) + 1];
      blocks_of(b, links, touching_.data() + first, touching_.data() + last, near, touched);
      fn(b, first, last, near, touched);
    }
  }
}

void StiffnessAssembly::layout(int bodies, int walls, const std::vector<ContactLink>& links) {
  bodies_ = bodies, walls_ = walls;
  const size_t nl = links.size();
  // Side s of contact k is item 2k + s; sides without a body go to the spare bucket `bodies`.
  std::vector<int32_t> key(2 * nl);
  for (size_t k = 0; k < nl; ++k) {
    key[2 * k] = links[k].body_i >= 0 ? links[k].body_i : bodies;
    key[2 * k + 1] = links[k].body_j >= 0 ? links[k].body_j : bodies;
  }
  counting_sort(key, size_t(bodies) + 1, touching_start_, touching_);
  std::vector<int32_t> wall_key(nl);
  for (size_t k = 0; k < nl; ++k) wall_key[k] = links[k].wall >= 0 ? links[k].wall : walls;
  counting_sort(wall_key, size_t(walls) + 1, on_wall_start_, on_wall_);

  // Column heights, and where each contact's blocks go in them.
  const int64_t n = 6 * int64_t(bodies) + walls;
  std::vector<int64_t> height(size_t(n) + 1, 0);
  other_block_.assign(touching_.size(), -1);
  wall_row_.assign(touching_.size(), -1);
  self_block_.assign(size_t(bodies), 0);
  for_each_body(bodies, links, [&](int32_t b, int64_t first, int64_t last, const std::vector<int32_t>& near,
                                   const std::vector<int32_t>& touched) {
    const int32_t body_rows = 6 * int32_t(near.size());
    for (int d = 0; d < 6; ++d) height[size_t(6 * b + d) + 1] = body_rows + int64_t(touched.size());
    self_block_[size_t(b)] = 6 * position(near, b);
    for (int64_t e = first; e < last; ++e) {
      const ContactLink& c = links[size_t(touching_[size_t(e)] >> 1)];
      const bool side_j = touching_[size_t(e)] & 1;
      const int32_t other = side_j ? c.body_i : c.body_j;
      if (other >= 0) other_block_[size_t(e)] = 6 * position(near, other);
      if (!side_j && c.wall >= 0) wall_row_[size_t(e)] = body_rows + position(touched, c.wall);
    }
  });
  // A loaded wall's column: the bodies against it, then its own diagonal.
  on_wall_block_.assign(on_wall_.size(), -1);
  std::vector<std::vector<int32_t>> wall_bodies(static_cast<size_t>(walls));
  for (int32_t l = 0; l < walls; ++l) {
    auto& list = wall_bodies[size_t(l)];
    for (int64_t e = on_wall_start_[size_t(l)]; e < on_wall_start_[size_t(l) + 1]; ++e)
      if (links[size_t(on_wall_[size_t(e)])].body_i >= 0) list.push_back(links[size_t(on_wall_[size_t(e)])].body_i);
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    for (int64_t e = on_wall_start_[size_t(l)]; e < on_wall_start_[size_t(l) + 1]; ++e) {
      const int32_t body = links[size_t(on_wall_[size_t(e)])].body_i;
      if (body >= 0) on_wall_block_[size_t(e)] = 6 * position(list, body);
    }
    height[size_t(6 * int64_t(bodies) + l) + 1] = 6 * int64_t(list.size()) + 1;
  }
  for (size_t c = 1; c < height.size(); ++c) height[c] += height[c - 1];

  K_.resize(n, n);
  K_.resizeNonZeros(Eigen::Index(height.back()));
  int* outer = K_.outerIndexPtr();
  int* inner = K_.innerIndexPtr();
  for (size_t c = 0; c < height.size(); ++c) outer[c] = int(height[c]);
  diagonal_.resize(size_t(n));
  // Each body's blocks again (blocks_of) rather than every body's lists kept from the pass above: a few entries a
  // body, sorted in cache, against a vector per body.
  for_each_body(bodies, links, [&](int32_t b, int64_t, int64_t, const std::vector<int32_t>& near,
                                   const std::vector<int32_t>& touched) {
    for (int d = 0; d < 6; ++d) {
      int* row = inner + outer[6 * b + d];
      for (const int32_t o : near)
        for (int r = 0; r < 6; ++r) *row++ = 6 * o + r;
      for (const int32_t l : touched) *row++ = 6 * bodies + l;
      diagonal_[size_t(6 * b + d)] = outer[6 * b + d] + self_block_[size_t(b)] + d;
    }
  });
  for (int32_t l = 0; l < walls; ++l) {
    int* row = inner + outer[6 * bodies + l];
    for (const int32_t o : wall_bodies[size_t(l)])
      for (int r = 0; r < 6; ++r) *row++ = 6 * o + r;
    *row = 6 * bodies + l;
    diagonal_[size_t(6 * bodies + l)] = outer[6 * bodies + l + 1] - 1;
  }
}

void StiffnessAssembly::assemble(const std::vector<ContactLink>& links, const std::vector<Mat3>& kc,
                                 const std::vector<Vec3>& f0, const std::vector<double>& weight, Eigen::VectorXd& f) {
  f.setZero(6 * int64_t(bodies_) + walls_);
#pragma omp parallel for schedule(dynamic, 256)
  for (int32_t b = 0; b < bodies_; ++b) assemble_body(b, links, kc, f0, weight, f);
  for (int32_t l = 0; l < walls_; ++l) assemble_wall(l, links, kc, f0, weight, f);
}

// Body b's six columns and forces. Its own block is summed as its upper triangle and mirrored, so K is
// symmetric to the bit; a cross block is the same product seen from either side.
void StiffnessAssembly::assemble_body(int32_t b, const std::vector<ContactLink>& links, const std::vector<Mat3>& kc,
                                      const std::vector<Vec3>& f0, const std::vector<double>& weight,
                                      Eigen::VectorXd& f) {
  double* value = K_.valuePtr();
  const int* outer = K_.outerIndexPtr();
  const int64_t column = outer[6 * b], height = outer[6 * b + 1] - outer[6 * b];
  std::fill(value + column, value + column + 6 * height, 0.0);
  const auto add = [&](int64_t row, int d, double v) { value[column + d * height + row] += v; };
  Vec6 force = Vec6::Zero();
  const int32_t self = self_block_[size_t(b)];
  for (int64_t e = touching_start_[size_t(b)]; e < touching_start_[size_t(b) + 1]; ++e) {
    const size_t k = size_t(touching_[size_t(e)] >> 1);
    const bool side_j = touching_[size_t(e)] & 1;
    if (weight[k] == 0) continue;  // released: its entries stay at zero
    const ContactLink& c = links[k];
    const Mat3 stiffness = weight[k] * kc[k];
    const Vec3 f_i = weight[k] * f0[k];
    const Mat36 gi = point_map(c.arm_i);
    const Mat36 gj = side_j || c.body_j >= 0 ? point_map(c.arm_j) : Mat36::Zero();
    const Mat36& g = side_j ? gj : gi;
    const Mat6 own = g.transpose() * stiffness * g;
    for (int d = 0; d < 6; ++d)
      for (int r = 0; r < 6; ++r) add(self + r, d, r <= d ? own(r, d) : own(d, r));
    if (side_j) force -= g.transpose() * f_i;
    else force += g.transpose() * f_i;
    if (other_block_[size_t(e)] >= 0) {
      // K(i, j) = -(gi^T kc gj); this column holds K(other, b): that block (side j) or its transpose (side i).
      const Mat6 kij = -(gi.transpose() * stiffness * gj);
      const int64_t row = other_block_[size_t(e)];
      for (int d = 0; d < 6; ++d)
        for (int r = 0; r < 6; ++r) add(row + r, d, side_j ? kij(r, d) : kij(d, r));
    }
    if (wall_row_[size_t(e)] >= 0) {
      const Vec6 kiw = -(gi.transpose() * stiffness * c.wall_normal);
      for (int d = 0; d < 6; ++d) add(wall_row_[size_t(e)], d, kiw(d));
    }
  }
  f.segment<6>(6 * b) = force;
}

void StiffnessAssembly::assemble_wall(int32_t l, const std::vector<ContactLink>& links, const std::vector<Mat3>& kc,
                                      const std::vector<Vec3>& f0, const std::vector<double>& weight,
                                      Eigen::VectorXd& f) {
  double* value = K_.valuePtr();
  const int64_t unknown = 6 * int64_t(bodies_) + l;
  const int64_t column = K_.outerIndexPtr()[unknown], height = K_.outerIndexPtr()[unknown + 1] - column;
  std::fill(value + column, value + column + height, 0.0);
  double force = 0;
  for (int64_t e = on_wall_start_[size_t(l)]; e < on_wall_start_[size_t(l) + 1]; ++e) {
    const size_t k = size_t(on_wall_[size_t(e)]);
    if (weight[k] == 0) continue;
    const ContactLink& c = links[k];
    const Mat3 stiffness = weight[k] * kc[k];
    const Vec3& n = c.wall_normal;
    value[column + height - 1] += n.dot(stiffness * n);
    force -= n.dot(weight[k] * f0[k]);
    if (on_wall_block_[size_t(e)] >= 0) {
      const Vec6 kiw = -(point_map(c.arm_i).transpose() * stiffness * n);
      for (int r = 0; r < 6; ++r) value[column + on_wall_block_[size_t(e)] + r] += kiw(r);
    }
  }
  f[unknown] = force;
}

}  // namespace creepdem
