// A sparse matrix whose first 6 n rows and columns are made of 6 x 6 blocks (n bodies, six unknowns each: the
// quasi-static stiffness K, also after a renumbering of whole bodies), stored as such: one column index per
// block, the block's 36 values in single precision, and the few other entries (the loaded walls' rows and
// columns) as compressed rows. Its product with a vector, summed in double, is what the multigrid V-cycle's
// finest level spends its time on; entry by entry (a column index and a gathered x for each of 40 million
// entries at full fidelity) it ran at about 1.5 billion entries a second a core whatever the values' precision,
// a block at a time the six x values are loaded once for 36 entries.
//
// Internal to the engine (core/src), header-only.
#pragma once
#include <Eigen/Core>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace creepdem {

// sum + row i of a compressed-row matrix times x, its entries added in order.
inline double add_row_times(double sum, const int* outer, const int* inner, const double* value, const double* x,
                            int i) {
  for (int k = outer[i]; k < outer[i + 1]; ++k) sum += value[k] * x[inner[k]];
  return sum;
}

class BlockRows {
 public:
  // From compressed rows (columns in any order within a row; a block missing entries gets zeros there). A block
  // row's blocks are kept in the order its rows first name them, so the sums' order is the input's, whatever
  // the thread count.
  void build(int rows, const int* outer, const int* inner, const double* value, int bodies) {
    rows_ = rows, bodies_ = bodies;
    const int edge = 6 * bodies;
    start_.assign(size_t(bodies) + 1, 0);
    rest_outer_.assign(size_t(rows) + 1, 0);
    // slot[c] of block column c in the block row at hand (-1: not seen), one array per thread, cleared after each
    // block row through the columns it named.
    const auto for_each_block_row = [&](const auto& fn) {
#pragma omp parallel
      {
        std::vector<int> slot(size_t(bodies), -1), named;
#pragma omp for schedule(dynamic, 512)
        for (int b = 0; b < bodies; ++b) {
          named.clear();
          for (int i = 6 * b; i < 6 * b + 6; ++i)
            for (int k = outer[i]; k < outer[i + 1]; ++k)
              if (inner[k] < edge && slot[size_t(inner[k] / 6)] < 0)
                slot[size_t(inner[k] / 6)] = int(named.size()), named.push_back(inner[k] / 6);
          fn(b, slot, named);
          for (const int c : named) slot[size_t(c)] = -1;
        }
      }
    };
    // Pass 1: each block row's block count, and the other entries' count per row.
    for_each_block_row([&](int b, const std::vector<int>&, const std::vector<int>& named) {
      start_[size_t(b) + 1] = int(named.size());
      for (int i = 6 * b; i < 6 * b + 6; ++i)
        for (int k = outer[i]; k < outer[i + 1]; ++k) rest_outer_[size_t(i) + 1] += inner[k] >= edge;
    });
    for (int i = edge; i < rows; ++i) rest_outer_[size_t(i) + 1] = outer[i + 1] - outer[i];
    for (size_t b = 0; b < size_t(bodies); ++b) start_[b + 1] += start_[b];
    for (size_t i = 0; i < size_t(rows); ++i) rest_outer_[i + 1] += rest_outer_[i];
    column_.resize(size_t(start_.back()));
    block_.resize(36 * size_t(start_.back()));
    rest_inner_.resize(size_t(rest_outer_.back()));
    rest_value_.resize(size_t(rest_outer_.back()));
    // Pass 2: the values.
    for_each_block_row([&](int b, const std::vector<int>& slot, const std::vector<int>& named) {
      const size_t first = size_t(start_[size_t(b)]);
      std::copy(named.begin(), named.end(), column_.begin() + long(first));
      std::fill(block_.begin() + long(36 * first), block_.begin() + long(36 * (first + named.size())), 0.0f);
      for (int i = 6 * b; i < 6 * b + 6; ++i) {
        int rest = rest_outer_[size_t(i)];
        for (int k = outer[i]; k < outer[i + 1]; ++k) {
          const int j = inner[k];
          if (j < edge)
            block_[36 * (first + size_t(slot[size_t(j / 6)])) + size_t(6 * (i - 6 * b) + j % 6)] = float(value[k]);
          else
            rest_inner_[size_t(rest)] = j, rest_value_[size_t(rest)] = value[k], ++rest;
        }
      }
    });
    for (int i = edge; i < rows; ++i)
      for (int k = outer[i], rest = rest_outer_[size_t(i)]; k < outer[i + 1]; ++k, ++rest)
        rest_inner_[size_t(rest)] = inner[k], rest_value_[size_t(rest)] = value[k];
  }
  bool empty() const { return rows_ == 0; }
  void clear() { rows_ = bodies_ = 0; }  // (its buffers kept for the next build)

  // y = A x, or y = b - A x (kResidual), rows split among the threads.
  template <bool kResidual>
  void times(const Eigen::VectorXd* b, const Eigen::VectorXd& x, Eigen::VectorXd& y) const {
    y.resize(rows_);
    const double* xs = x.data();
#pragma omp parallel for schedule(static)
    for (int body = 0; body < bodies_; ++body) {
      double sum[6] = {0, 0, 0, 0, 0, 0};
      for (int s = start_[size_t(body)]; s < start_[size_t(body) + 1]; ++s) {
        const float* a = block_.data() + 36 * size_t(s);
        const double* xb = xs + 6 * size_t(column_[size_t(s)]);
        for (int r = 0; r < 6; ++r)
          for (int c = 0; c < 6; ++c) sum[r] += double(a[6 * r + c]) * xb[c];
      }
      for (int r = 0; r < 6; ++r) {
        const int i = 6 * body + r;
        const double row = add_row_times(sum[r], rest_outer_.data(), rest_inner_.data(), rest_value_.data(), xs, i);
        y[i] = kResidual ? (*b)[i] - row : row;
      }
    }
    for (int i = 6 * bodies_; i < rows_; ++i) {  // the walls' rows: few, long
      const double row = add_row_times(0.0, rest_outer_.data(), rest_inner_.data(), rest_value_.data(), xs, i);
      y[i] = kResidual ? (*b)[i] - row : row;
    }
  }

 private:
  int rows_ = 0, bodies_ = 0;
  std::vector<int> start_, column_;  // block row b's blocks: start_[b] .. start_[b + 1], their block columns
  std::vector<float> block_;         // 36 values a block, row by row
  std::vector<int> rest_outer_, rest_inner_;  // every other entry, as compressed rows over all rows
  std::vector<double> rest_value_;
};

}  // namespace creepdem
