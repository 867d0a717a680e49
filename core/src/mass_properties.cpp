// Mass properties of a union of overlapping spheres, integrated column by column: the bounding box is cut
// into cells x cells square columns along z; in each column every sphere covers one z-interval, the
// intervals are merged (so overlaps count once, unlike a plain sum of sphere inertias) and the moments
// along z are integrated exactly. Only the x-y direction is sampled (midpoint rule per column), so the
// error is far below a voxel count's at the same `cells`, and the cost is O(intervals log intervals)
// instead of O(cells^3 x members).
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace creepdem {

namespace {
struct Interval {
  double z0, z1;
};
}  // namespace

MassProperties union_mass_properties(const std::vector<Vec3>& centres, const std::vector<double>& radii,
                                     double density, int cells) {
  if (centres.empty() || centres.size() != radii.size())
    throw Error(fmt::format("union_mass_properties: {} centres but {} radii", centres.size(), radii.size()));
  if (cells < 1) throw Error(fmt::format("union_mass_properties: cells = {} must be >= 1", cells));
  Vec3 lo = centres[0], hi = centres[0];
  for (size_t s = 0; s < centres.size(); ++s) {
    if (!(radii[s] > 0)) throw Error(fmt::format("union_mass_properties: sphere {} has radius {}", s, radii[s]));
    lo = lo.cwiseMin(centres[s] - Vec3::Constant(radii[s]));
    hi = hi.cwiseMax(centres[s] + Vec3::Constant(radii[s]));
  }
  // Work relative to the box centre: the second moments then keep their digits when the clump sits far
  // from the origin (cov = second - V c c^T would otherwise cancel).
  const Vec3 origin = 0.5 * (lo + hi);
  const double h = (hi - lo).maxCoeff() / cells;
  const int nx = std::max(1, int(std::ceil((hi.x() - lo.x()) / h - 1e-9)));
  const int ny = std::max(1, int(std::ceil((hi.y() - lo.y()) / h - 1e-9)));
  auto column_x = [&](int a) { return lo.x() + (a + 0.5) * h - origin.x(); };
  auto column_y = [&](int b) { return lo.y() + (b + 0.5) * h - origin.y(); };

  // Every sphere visits only the columns under its own disc, twice: once to count the intervals per
  // column, once to file them, so the intervals end up grouped by column without a global sort.
  const size_t columns = size_t(nx) * size_t(ny);
  std::vector<uint32_t> start(columns + 1, 0);
  std::vector<uint32_t> fill;  // next free slot of each column (pass 1)
  std::vector<Interval> iv;
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (size_t k = 0; k < columns; ++k) start[k + 1] += start[k];
      iv.resize(start[columns]);
      fill.assign(start.begin(), start.end() - 1);
    }
    for (size_t s = 0; s < centres.size(); ++s) {
      const Vec3 c = centres[s] - origin;
      const double r = radii[s], r2 = r * r;
      const int a0 = std::max(0, int(std::floor((centres[s].x() - r - lo.x()) / h)));
      const int a1 = std::min(nx - 1, int(std::floor((centres[s].x() + r - lo.x()) / h)));
      const int b0 = std::max(0, int(std::floor((centres[s].y() - r - lo.y()) / h)));
      const int b1 = std::min(ny - 1, int(std::floor((centres[s].y() + r - lo.y()) / h)));
      for (int a = a0; a <= a1; ++a) {
        const double dx = column_x(a) - c.x();
        for (int b = b0; b <= b1; ++b) {
          const double dy = column_y(b) - c.y();
          const double d2 = dx * dx + dy * dy;
          if (d2 >= r2) continue;
          const size_t col = size_t(a) * ny + b;
          if (pass == 0) {
            ++start[col + 1];
          } else {
            const double half = std::sqrt(r2 - d2);
            iv[fill[col]++] = {c.z() - half, c.z() + half};
          }
        }
      }
    }
  }

  // Moments of the union: integral of 1, x, x x^T over the solid (divided by the column area A = h^2 until the end).
  double m0 = 0;
  Vec3 m1 = Vec3::Zero();
  Mat3 m2 = Mat3::Zero();
  const double cell_var = h * h / 12.0;  // integral of (x - x_column)^2 over a column's square section, / A
  auto add = [&](size_t column, double z0, double z1) {
    const double x = column_x(int(column / ny)), y = column_y(int(column % ny));
    const double len = z1 - z0, mz = 0.5 * (z1 * z1 - z0 * z0), mzz = (z1 * z1 * z1 - z0 * z0 * z0) / 3.0;
    m0 += len;
    m1 += Vec3(x * len, y * len, mz);
    m2(0, 0) += (x * x + cell_var) * len;
    m2(1, 1) += (y * y + cell_var) * len;
    m2(2, 2) += mzz;
    m2(0, 1) += x * y * len;
    m2(0, 2) += x * mz;
    m2(1, 2) += y * mz;
  };
  for (size_t col = 0; col < columns; ++col) {
    // Merge the overlapping intervals of one column (a handful) into disjoint runs.
    const auto first = iv.begin() + start[col], last = iv.begin() + start[col + 1];
    if (first == last) continue;
    std::sort(first, last, [](const Interval& p, const Interval& q) { return p.z0 < q.z0; });
    double z0 = first->z0, z1 = first->z1;
    for (auto it = first + 1; it != last; ++it) {
      if (it->z0 > z1) {
        add(col, z0, z1);
        z0 = it->z0;
      }
      z1 = std::max(z1, it->z1);
    }
    add(col, z0, z1);
  }
  m2(1, 0) = m2(0, 1), m2(2, 0) = m2(0, 2), m2(2, 1) = m2(1, 2);

  const double area = h * h;
  MassProperties mp;
  mp.volume = area * m0;
  mp.mass = density * mp.volume;
  const Vec3 centre_local = m1 / m0;
  mp.centre = origin + centre_local;
  // Inertia about the centre: rho * integral(|r|^2 I - r r^T) with r = x - centre.
  const Mat3 cov = area * (m2 - m0 * centre_local * centre_local.transpose());
  mp.inertia = density * (cov.trace() * Mat3::Identity() - cov);
  return mp;
}

}  // namespace creepdem
