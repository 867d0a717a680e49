// A uniform cell grid over the specimen box for "does this sphere overlap any placed sphere?" and "how much
// room has it to grow?" queries: random sequential addition (clumps stage), free-space insertion and
// gap-limited growth (mortar_fill stage).
// Header-only, no engine types.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace creepdem::specimen {

class SphereGrid {
 public:
  // Box [0, L[0]] x [0, L[1]] x [0, L[2]], cells of about `cell` (m) on a side.
  SphereGrid(const std::array<double, 3>& L, double cell) : L_(L) {
    for (int k = 0; k < 3; ++k) {
      n_[k] = std::clamp(int(std::floor(L[k] / cell)), 1, 1024);
      w_[k] = L[k] / n_[k];
    }
    cells_.resize(size_t(n_[0]) * n_[1] * n_[2]);
  }

  void insert(const std::array<double, 3>& x, double r) {
    const int32_t id = int32_t(r_.size());
    x_.push_back(x), r_.push_back(r);
    rmax_ = std::max(rmax_, r);
    cells_[cell_index(x)].push_back(id);
  }

  // True when a sphere (x, r) would overlap a placed one by more than `tolerance` (m).
  bool overlaps(const std::array<double, 3>& x, double r, double tolerance = 0.0) const {
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::max(0, int(std::floor((x[k] - r - rmax_) / w_[k])));
      hi[k] = std::min(n_[k] - 1, int(std::floor((x[k] + r + rmax_) / w_[k])));
    }
    for (int c = lo[2]; c <= hi[2]; ++c)
      for (int b = lo[1]; b <= hi[1]; ++b)
        for (int a = lo[0]; a <= hi[0]; ++a)
          for (int32_t id : cells_[(size_t(c) * n_[1] + b) * n_[0] + a]) {
            const double reach = r + r_[id] - tolerance;
            double d2 = 0;
            for (int k = 0; k < 3; ++k) d2 += (x[k] - x_[id][k]) * (x[k] - x_[id][k]);
            if (d2 < reach * reach) return true;
          }
    return false;
  }

  // How much a sphere (x, r) may grow: the smallest, over the placed spheres within `reach` of its surface
  // (ignoring index `self`), of half the gap to it (negative when overlapping) plus `push` times the smaller
  // of the two radii; `reach` when there is none. The push lets growth press into a neighbour by a set
  // fraction of the smaller sphere, so a big sphere cannot bury a small one in one update.
  double growth_room(const std::array<double, 3>& x, double r, double reach, double push, int32_t self = -1) const {
    int lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::max(0, int(std::floor((x[k] - r - 2 * reach - rmax_) / w_[k])));
      hi[k] = std::min(n_[k] - 1, int(std::floor((x[k] + r + 2 * reach + rmax_) / w_[k])));
    }
    double best = reach;
    for (int c = lo[2]; c <= hi[2]; ++c)
      for (int b = lo[1]; b <= hi[1]; ++b)
        for (int a = lo[0]; a <= hi[0]; ++a)
          for (int32_t id : cells_[(size_t(c) * n_[1] + b) * n_[0] + a]) {
            if (id == self) continue;
            double d2 = 0;
            for (int k = 0; k < 3; ++k) d2 += (x[k] - x_[id][k]) * (x[k] - x_[id][k]);
            const double lim = r + r_[id] + 2 * reach;  // beyond this the neighbour cannot limit growth
            if (d2 >= lim * lim) continue;
            best = std::min(best, 0.5 * (std::sqrt(d2) - r - r_[id]) + push * std::min(r, r_[id]));
          }
    return best;
  }

  size_t size() const { return r_.size(); }

 private:
  size_t cell_index(const std::array<double, 3>& x) const {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = std::clamp(int(std::floor(x[k] / w_[k])), 0, n_[k] - 1);
    return (size_t(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
  }
  std::array<double, 3> L_;
  int n_[3];
  double w_[3];
  double rmax_ = 0;
  std::vector<std::vector<int32_t>> cells_;
  std::vector<std::array<double, 3>> x_;
  std::vector<double> r_;
};

// The order in which to hand points to the engine so that bodies close in space get close indices: by cell of
// a grid of about `cell` (m) over the box [0, L], cells row by row (x fastest, then y, then z), and in a cell in
// the points' own order (so the order depends on the positions only). Why: the engine's arrays follow the
// particles' indices; with the particles at random places each pair reads its partner from anywhere in memory
// (the engine's pair list itself runs in cell order in a large world, World::spatial_pair_order_from, which
// keeps the threads' ranges of it apart in space, but its reads still follow the indices). Returns, for each
// new position, the index of the point that takes it.
inline std::vector<size_t> cell_order(const std::vector<std::array<double, 3>>& x, const std::array<double, 3>& L,
                                      double cell) {
  int n[3];
  for (int k = 0; k < 3; ++k) n[k] = std::clamp(int(std::floor(L[k] / cell)), 1, 4096);
  std::vector<uint64_t> key(x.size());
  for (size_t p = 0; p < x.size(); ++p) {
    uint64_t c[3];
    for (int k = 0; k < 3; ++k) c[k] = uint64_t(std::clamp(int(std::floor(x[p][k] / L[k] * n[k])), 0, n[k] - 1));
    key[p] = (c[2] * uint64_t(n[1]) + c[1]) * uint64_t(n[0]) + c[0];
  }
  std::vector<size_t> order(x.size());
  for (size_t p = 0; p < order.size(); ++p) order[p] = p;
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] < key[b]; });
  return order;
}

}  // namespace creepdem::specimen
