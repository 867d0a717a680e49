// Broad phase: a cell grid finds every pair closer than r_i + r_j + skin, and every particle
// within r + skin of a wall. The new list is merged with the old one so contacts keep their history;
// bonded contacts are kept even when they have separated beyond the skin.
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace creepdem {

namespace {
struct Candidate {
  int32_t i, j;
  int8_t img[3];
};
}  // namespace

bool World::needs_rebuild() const {
  const auto& P = particles;
  if (!pairs_valid_ || build_pos_.size() != P.size() || build_wall_pos_.size() != walls.size()) return true;
  // The largest squared displacement since the last rebuild (a max is exact in any order, so the parallel
  // reduction is deterministic); one square root at the end.
  double max2 = 0;
  const size_t n = P.size();
#pragma omp parallel for schedule(static) reduction(max : max2)
  for (size_t p = 0; p < n; ++p) max2 = std::max(max2, (P.pos[p] - build_pos_[p]).squaredNorm());
  double wall_move = 0;
  for (size_t w = 0; w < walls.size(); ++w)
    wall_move = std::max(wall_move, std::abs((walls[w].point - build_wall_pos_[w]).dot(walls[w].normal)));
  // Two particles closing on each other each move at most half the skin before a pair can be missed.
  return std::sqrt(max2) + wall_move > 0.5 * skin_;
}

void World::rebuild_pairs() {
  auto& P = particles;
  const size_t n = P.size();
  if (settings.skin > 0) {
    skin_ = settings.skin;
  } else {
    double mean_d = 0;
    for (size_t p = 0; p < n; ++p) mean_d += 2 * P.radius[p];
    skin_ = n ? 0.1 * mean_d / n : 1e-4;
  }
  // Wrap positions into the periodic box (only here, so images stay valid between rebuilds).
  if (box.enabled) {
    const Vec3 L = box.length();
    for (size_t p = 0; p < n; ++p)
      for (int d = 0; d < 3; ++d) {
        double& x = P.pos[p][d];
        x -= L[d] * std::floor((x - box.lo[d]) / L[d]);
      }
  }
  double rmax = 0;
  for (size_t p = 0; p < n; ++p) rmax = std::max(rmax, P.radius[p]);
  // Cells half the largest reach (2 rmax + skin) wide, and each particle scans only the cells its own reach
  // (r + rmax + skin) overlaps: in a specimen most particles are small clump members beside large mortar
  // spheres, and a grid sized by the largest pair made each of them test ~240 others for ~4 neighbours
  // (mortar_fill's 470 rebuilds were a fifth of its time).
  double cell = std::max(0.5 * (2 * rmax + skin_), 1e-12);

  Vec3 lo, hi;
  if (box.enabled) {
    lo = box.lo, hi = box.hi;
  } else {
    lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
    for (size_t p = 0; p < n; ++p) lo = lo.cwiseMin(P.pos[p]), hi = hi.cwiseMax(P.pos[p]);
    if (n == 0) lo = hi = Vec3::Zero();
  }
  int nc[3];
  const auto size_grid = [&] {
    for (int d = 0; d < 3; ++d)  // an open grid has a cell beyond the last particle's
      nc[d] = std::min(std::max(1, int(std::floor((hi[d] - lo[d]) / cell)) + (box.enabled ? 0 : 1)), 1 << 10);
    return double(nc[0]) * nc[1] * nc[2];
  };
  // At most ~8 cells a particle (and a million in any case): a few spheres flung far from an open specimen would
  // otherwise ask for up to 1024^3 cells (4 GB of cell starts). Wider cells only mean more distance tests.
  const double max_cells = std::max(1e6, 8.0 * double(n));
  for (double cells = size_grid(); cells > max_cells; cells = size_grid()) cell *= 1.01 * std::cbrt(cells / max_cells);
  const double cw[3] = {box.enabled ? (hi[0] - lo[0]) / nc[0] : cell, box.enabled ? (hi[1] - lo[1]) / nc[1] : cell,
                        box.enabled ? (hi[2] - lo[2]) / nc[2] : cell};
  auto cell_of = [&](const Vec3& x, int d) {
    int c = int(std::floor((x[d] - lo[d]) / cw[d]));
    return std::clamp(c, 0, nc[d] - 1);
  };
  const size_t ncell = size_t(nc[0]) * nc[1] * nc[2];
  // The particles sorted by cell (a counting sort, stable: a cell's particles in index order), with what the
  // distance test reads copied next to each other: a row of cells is one contiguous run of memory. The linked
  // list this replaces (a head per cell, a next per particle) spent most of the search waiting on the load of
  // the next index.
  std::vector<int32_t> start(ncell + 1, 0), cidx(n);
#pragma omp parallel for schedule(static)
  for (size_t p = 0; p < n; ++p)
    cidx[p] = int32_t((size_t(cell_of(P.pos[p], 2)) * nc[1] + cell_of(P.pos[p], 1)) * nc[0] + cell_of(P.pos[p], 0));
  for (size_t p = 0; p < n; ++p) ++start[size_t(cidx[p]) + 1];
  std::partial_sum(start.begin(), start.end(), start.begin());
  struct Member {
    double x, y, z, r;
    int32_t id, clump;
  };
  std::vector<Member> sorted(n);
  {
    std::vector<int32_t> fill(start.begin(), start.end() - 1);
    for (size_t p = 0; p < n; ++p)
      sorted[size_t(fill[size_t(cidx[p])]++)] = {P.pos[p][0], P.pos[p][1], P.pos[p][2], P.radius[p], int32_t(p),
                                                 P.clump[p]};
  }
  const Vec3 L = box.length();
  // Candidates: every particle's own (i = p), sorted by partner. Particles are split into chunks of consecutive
  // indices that the threads take as they come free (a clump member and a mortar sphere cost very different
  // amounts: one range per thread left one thread waiting for the other), and the chunks' lists are joined in
  // order, so the list is sorted by (i, j) and the same for any thread count and timing.
  constexpr size_t kChunk = 256;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<Candidate>> parts(chunks);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < chunks; ++t) {
    std::vector<Candidate>& mine = parts[t];
    const size_t begin = t * kChunk, end = std::min(n, begin + kChunk);
    mine.reserve((end - begin) * 8);
    for (size_t p = begin; p < end; ++p) {
      const size_t first = mine.size();
      const double px = P.pos[p][0], py = P.pos[p][1], pz = P.pos[p][2], pr = P.radius[p];
      const int32_t pclump = P.clump[p];
      // The cells p's reach overlaps along each axis, unwrapped (a periodic box's images lie outside 0..nc-1);
      // a hair wider than exact, so that rounding at a cell face cannot lose a pair.
      const double reach_p = pr + rmax + skin_;
      int first_cell[3], last_cell[3];
      for (int d = 0; d < 3; ++d) {
        const double x = (P.pos[p][d] - lo[d]) / cw[d], span = reach_p / cw[d];
        first_cell[d] = int(std::floor(x - span - 1e-9)), last_cell[d] = int(std::floor(x + span + 1e-9));
        // An open grid's cells hold, clamped, whatever lies beyond its ends (the grid is at most 1024 cells a
        // side): so are the ranges.
        if (!box.enabled)
          first_cell[d] = std::clamp(first_cell[d], 0, nc[d] - 1), last_cell[d] = std::clamp(last_cell[d], 0, nc[d] - 1);
      }
      // Along x, consecutive cells of one image are consecutive in `sorted`: one run of memory each.
      const auto scan_run = [&](size_t c_first, size_t c_last, const int8_t img[3]) {
        // j's image shift: j lies across the periodic boundary, seen from p's side.
        const double sx = img[0] * L[0], sy = img[1] * L[1], sz = img[2] * L[2];
        for (int32_t e = start[c_first], e_end = start[c_last + 1]; e < e_end; ++e) {
          const Member& m = sorted[size_t(e)];
          if (size_t(m.id) <= p) continue;
          if (pclump >= 0 && pclump == m.clump) continue;  // members of one rigid clump
          const double ex = m.x - px + sx, ey = m.y - py + sy, ez = m.z - pz + sz;
          const double reach = pr + m.r + skin_;
          if (ex * ex + ey * ey + ez * ez < reach * reach) mine.push_back({int32_t(p), m.id, {img[0], img[1], img[2]}});
        }
      };
      const auto wrap = [&](int q, int d, int8_t& img) {
        const int k = q >= 0 ? q / nc[d] : -((-q + nc[d] - 1) / nc[d]);  // floor(q / nc)
        img = int8_t(k);
        return q - k * nc[d];
      };
      for (int qz = first_cell[2]; qz <= last_cell[2]; ++qz)
        for (int qy = first_cell[1]; qy <= last_cell[1]; ++qy) {
          int8_t img[3] = {0, 0, 0};
          const size_t row = (size_t(wrap(qz, 2, img[2])) * nc[1] + size_t(wrap(qy, 1, img[1]))) * nc[0];
          for (int qx = first_cell[0]; qx <= last_cell[0];) {
            const int wx = wrap(qx, 0, img[0]);
            const int run = std::min(last_cell[0] - qx, nc[0] - 1 - wx);  // up to the box's face
            scan_run(row + size_t(wx), row + size_t(wx + run), img);
            qx += run + 1;
          }
        }
      for (size_t w = 0; w < walls.size(); ++w) {
        if (!walls[w].enabled) continue;
        const double s = (P.pos[p] - walls[w].point).dot(walls[w].normal);
        if (s < P.radius[p] + skin_) mine.push_back({int32_t(p), -int32_t(w) - 1, {0, 0, 0}});
      }
      std::sort(mine.begin() + long(first), mine.end(), [](const Candidate& a, const Candidate& b) { return a.j < b.j; });
    }
  }
  std::vector<Candidate> cand;
  size_t total = 0;
  for (const auto& part : parts) total += part.size();
  cand.reserve(total);
  for (const auto& part : parts) cand.insert(cand.end(), part.begin(), part.end());
  auto key_less = [](int32_t ai, int32_t aj, int32_t bi, int32_t bj) { return ai != bi ? ai < bi : aj < bj; };

  // Merge: keep the history of pairs present in both; keep bonded old pairs not found.
  PairList fresh;
  fresh.history_stride = pairs.history_stride;
  fresh.resize(0);
  size_t reserve = cand.size() + 16;
  fresh.i.reserve(reserve), fresh.j.reserve(reserve), fresh.flags.reserve(reserve);
  size_t o = 0;
  const size_t H = pairs.history_stride;
  auto push_old = [&](size_t k) {
    fresh.i.push_back(pairs.i[k]), fresh.j.push_back(pairs.j[k]);
    for (int d = 0; d < 3; ++d) fresh.image[d].push_back(pairs.image[d][k]);
    fresh.flags.push_back(pairs.flags[k]), fresh.model.push_back(pairs.model[k]);
    fresh.param_set.push_back(pairs.param_set[k]);
    fresh.history.insert(fresh.history.end(), pairs.history.begin() + k * H, pairs.history.begin() + (k + 1) * H);
    fresh.fn.push_back(pairs.fn[k]), fresh.fs.push_back(pairs.fs[k]), fresh.normal.push_back(pairs.normal[k]);
    fresh.overlap.push_back(pairs.overlap[k]);
  };
  auto push_new = [&](const Candidate& c) {
    fresh.i.push_back(c.i), fresh.j.push_back(c.j);
    for (int d = 0; d < 3; ++d) fresh.image[d].push_back(c.img[d]);
    fresh.flags.push_back(0), fresh.model.push_back(0), fresh.param_set.push_back(0);
    fresh.history.insert(fresh.history.end(), H, 0.0);
    fresh.fn.push_back(0), fresh.fs.push_back(Vec3::Zero()), fresh.normal.push_back(Vec3::Zero());
    fresh.overlap.push_back(0);
  };
  // A bonded pair beyond the skin keeps its history; its periodic image is recomputed (positions wrapped).
  auto push_kept_bond = [&](size_t k) {
    push_old(k);
    if (box.enabled && pairs.j[k] >= 0) {
      const Vec3 d = P.pos[pairs.j[k]] - P.pos[pairs.i[k]];
      for (int a = 0; a < 3; ++a) fresh.image[a].back() = int8_t(-std::lround(d[a] / L[a]));
    }
  };
  for (const auto& c : cand) {
    while (o < pairs.size() && key_less(pairs.i[o], pairs.j[o], c.i, c.j)) {
      if (pairs.flags[o] & kBonded) push_kept_bond(o);
      ++o;
    }
    if (o < pairs.size() && pairs.i[o] == c.i && pairs.j[o] == c.j) {
      push_old(o);
      for (int d = 0; d < 3; ++d) fresh.image[d].back() = c.img[d];
      ++o;
    } else {
      push_new(c);
    }
  }
  for (; o < pairs.size(); ++o)
    if (pairs.flags[o] & kBonded) push_kept_bond(o);
  pairs = std::move(fresh);
  build_pos_ = P.pos;
  build_wall_pos_.clear();
  for (const auto& w : walls) build_wall_pos_.push_back(w.point);
  pairs_valid_ = true;
  incidence_valid_ = false;
  ++neighbor_builds;
}

}  // namespace creepdem
