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

#include "counting_sort.hpp"

namespace creepdem {

namespace {
struct Candidate {
  int32_t i, j;
  int8_t img[3];
};
}  // namespace

bool World::needs_rebuild(const double* known_moved2) const {
  const auto& P = particles;
  if (!pairs_valid_ || build_pos_.size() != P.size() || build_wall_pos_.size() != walls.size()) return true;
  // The largest squared displacement since the last rebuild (a max is exact in any order, so the parallel
  // reduction is deterministic); one square root at the end. advance() knows it from its pass between the steps.
  double max2 = known_moved2 ? *known_moved2 : 0.0;
  if (!known_moved2) {
    const ParticleSplit split = particle_split();
#pragma omp parallel reduction(max : max2) num_threads(step_threads())
    {
      const ParticleSplit::Part mine = split.part(size_t(omp_get_thread_num()), size_t(omp_get_num_threads()));
      for (size_t e = mine.begin; e < mine.end; ++e) {
        const size_t p = mine.particle(e);
        max2 = std::max(max2, (P.pos[p] - build_pos_[p]).squaredNorm());
      }
    }
  }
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
  std::vector<int32_t> start, cidx(n), by_cell;
#pragma omp parallel for schedule(static)
  for (size_t p = 0; p < n; ++p)
    cidx[p] = int32_t((size_t(cell_of(P.pos[p], 2)) * nc[1] + cell_of(P.pos[p], 1)) * nc[0] + cell_of(P.pos[p], 0));
  counting_sort(cidx, ncell, start, by_cell);
  struct Member {
    double x, y, z, r;
    int32_t id, clump;
  };
  std::vector<Member> sorted(n);
#pragma omp parallel for schedule(static)
  for (size_t e = 0; e < n; ++e) {
    const size_t p = size_t(by_cell[e]);
    sorted[e] = {P.pos[p][0], P.pos[p][1], P.pos[p][2], P.radius[p], int32_t(p), P.clump[p]};
  }
  const Vec3 L = box.length();
  // The particles' order in the pair list (their rank): index order in a small world; from
  // spatial_pair_order_from particles on, this rebuild's cell order (by_cell), so that particles close in space
  // have their pairs close in the list whatever their indices (the clumps' members come before every mortar
  // sphere, which left most mortar spheres beside a clump with pairs in two threads' ranges of the list:
  // continued sums, forces.cpp). A pair keeps i < j by index either way; only the list's order changes.
  const bool spatial = spatial_pair_order_from > 0 && n >= spatial_pair_order_from;
  std::vector<int32_t> order(n);
  if (spatial)
    order = by_cell;
  else
    std::iota(order.begin(), order.end(), 0);
  std::vector<uint32_t> rank(n);
  for (size_t e = 0; e < n; ++e) rank[size_t(order[e])] = uint32_t(e);
  // Candidates: every particle's own (i = p), sorted by partner. Particles are split into chunks of consecutive
  // ranks that the threads take as they come free (a clump member and a mortar sphere cost very different
  // amounts: one range per thread left one thread waiting for the other), and the chunks' lists are joined in
  // order, so the list is sorted by (rank(i), j) and the same for any thread count and timing.
  constexpr size_t kChunk = 256;
  const size_t chunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<Candidate>> parts(chunks);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < chunks; ++t) {
    std::vector<Candidate>& mine = parts[t];
    const size_t begin = t * kChunk, end = std::min(n, begin + kChunk);
    mine.reserve((end - begin) * 8);
    for (size_t r = begin; r < end; ++r) {
      const size_t p = size_t(order[r]);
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
  // Merge, chunk by chunk (in parallel): keep the history of pairs present in both lists; keep bonded old pairs
  // not found. The old list is sorted by (rank(i), j) under the rank of its own rebuild, whose order of the
  // particles may differ from this one's: its pairs are first grouped by their i's rank now (a stable counting
  // sort, which keeps each particle's pairs in j order). A chunk's candidates are its particles' own (i in the
  // chunk), so each chunk merges with the old pairs of its own particles, and the chunks' outputs, joined in
  // chunk order, are the one serial merge's. (Old pairs of a particle beyond the count, if any: the last chunk.)
  std::vector<int32_t> old_key(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k)
    old_key[k] = size_t(pairs.i[k]) < n ? int32_t(rank[size_t(pairs.i[k])]) : int32_t(n);
  std::vector<uint32_t> old_start;
  std::vector<int32_t> old_order;
  counting_sort(old_key, n + 1, old_start, old_order);
  auto key_less = [](uint32_t ai, int32_t aj, uint32_t bi, int32_t bj) { return ai != bi ? ai < bi : aj < bj; };
  struct Source {
    uint32_t old, candidate;  // the old pair (kOld, kBond) and the chunk's candidate (kOld, kNew)
    uint8_t kind;             // kOld: found again, kBond: a kept bond beyond the skin, kNew
  };
  enum : uint8_t { kOld, kBond, kNew };
  const size_t merge_chunks = std::max<size_t>(chunks, 1);  // with no particles, one chunk keeps the old bonds
  parts.resize(merge_chunks);
  std::vector<std::vector<Source>> merged(merge_chunks);
  std::vector<size_t> offset(merge_chunks + 1, 0);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < merge_chunks; ++t) {
    const std::vector<Candidate>& cand = parts[t];
    std::vector<Source>& out = merged[t];
    out.reserve(cand.size() + 4);
    // The old pairs of the chunk's particles, in (rank(i), j) order: old_order[o] for o from the chunk's first
    // rank's start to o_end.
    size_t o = old_start[std::min(n, t * kChunk)];
    const size_t o_end = t + 1 == merge_chunks ? pairs.size() : old_start[std::min(n, (t + 1) * kChunk)];
    for (size_t c = 0; c < cand.size(); ++c) {
      const uint32_t c_rank = rank[size_t(cand[c].i)];
      for (; o < o_end; ++o) {
        const size_t k = size_t(old_order[o]);
        if (!key_less(uint32_t(old_key[k]), pairs.j[k], c_rank, cand[c].j)) break;
        if (pairs.flags[k] & kBonded) out.push_back({uint32_t(k), 0, kBond});
      }
      const size_t k = o < o_end ? size_t(old_order[o]) : 0;
      if (o < o_end && pairs.i[k] == cand[c].i && pairs.j[k] == cand[c].j) {
        out.push_back({uint32_t(k), uint32_t(c), kOld});
        ++o;
      } else {
        out.push_back({0, uint32_t(c), kNew});
      }
    }
    for (; o < o_end; ++o) {
      const size_t k = size_t(old_order[o]);
      if (pairs.flags[k] & kBonded) out.push_back({uint32_t(k), 0, kBond});
    }
    offset[t + 1] = out.size();
  }
  std::partial_sum(offset.begin(), offset.end(), offset.begin());

  PairList fresh;
  fresh.history_stride = pairs.history_stride;
  fresh.resize(offset.back());
  const size_t H = size_t(pairs.history_stride);
#pragma omp parallel for schedule(dynamic, 1)
  for (size_t t = 0; t < merge_chunks; ++t) {
    for (size_t m = 0; m < merged[t].size(); ++m) {
      const Source& src = merged[t][m];
      const size_t f = offset[t] + m, k = src.old;
      if (src.kind == kNew) {
        const Candidate& c = parts[t][src.candidate];
        fresh.i[f] = c.i, fresh.j[f] = c.j;
        for (int d = 0; d < 3; ++d) fresh.image[d][f] = c.img[d];
        continue;  // flags, model, history and forces start at zero
      }
      fresh.i[f] = pairs.i[k], fresh.j[f] = pairs.j[k];
      fresh.flags[f] = pairs.flags[k], fresh.model[f] = pairs.model[k], fresh.param_set[f] = pairs.param_set[k];
      std::copy_n(pairs.history.begin() + long(k * H), H, fresh.history.begin() + long(f * H));
      fresh.fn[f] = pairs.fn[k], fresh.fs[f] = pairs.fs[k], fresh.normal[f] = pairs.normal[k];
      fresh.overlap[f] = pairs.overlap[k];
      // A pair found again takes the image the search found (positions were wrapped); a bonded pair beyond the
      // skin keeps its history and its periodic image is recomputed.
      for (int d = 0; d < 3; ++d)
        fresh.image[d][f] = src.kind == kOld ? parts[t][src.candidate].img[d] : pairs.image[d][k];
      if (src.kind == kBond && box.enabled && pairs.j[k] >= 0) {
        const Vec3 d = P.pos[size_t(pairs.j[k])] - P.pos[size_t(pairs.i[k])];
        for (int a = 0; a < 3; ++a) fresh.image[a][f] = int8_t(-std::lround(d[a] / L[a]));
      }
    }
  }
  pairs = std::move(fresh);
  build_pos_ = P.pos;
  build_wall_pos_.clear();
  for (const auto& w : walls) build_wall_pos_.push_back(w.point);
  pairs_valid_ = true;
  incidence_valid_ = false;
  ++neighbor_builds;
}

}  // namespace creepdem
