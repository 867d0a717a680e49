// Stage `clumps`: the coarse aggregates as irregular rigid clumps of overlapping spheres (paper Sec. 3.1,
// Fig. 7a), placed at random without overlap in the wall box.
//
// For every diameter on the blackboard ("coarse_diameters", volume-equivalent) a random shape is drawn
// (clump_shape.hpp: 3-8 members inside a random ellipsoid, union volume scaled to the sphere of that
// diameter). The shapes are placed largest first by random sequential addition: a uniformly random
// orientation and a uniformly random position that keeps the whole clump inside the box, accepted when no
// member overlaps a member of an earlier clump (sphere_grid.hpp). A clump that finds no place within
// max_attempts tries stops the stage with an error. The six walls of the box are created when missing
// ("bottom", "top", "xmin", "xmax", "ymin", "ymax", normals pointing inward).
//
// Each clump becomes phase-0 spheres with group = its clump index, then one engine clump (mass properties
// by the engine's voxel integration of the union, at the aggregate density). From cell_order_from member
// spheres on, the clumps go to the engine in cell order of their centres (sphere_grid.hpp's cell_order);
// blackboard "clump_diameters" = each engine clump's diameter, in engine order.
#include "clump_shape.hpp"
#include "sphere_grid.hpp"

#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>

namespace {

using creepdem::number_param;
using namespace creepdem::specimen;

using Mat = std::array<std::array<double, 3>, 3>;

// A uniformly random rotation (Shoemake's unit quaternion from three uniform numbers).
template <class Uniform> Mat random_rotation(Uniform&& uniform) {
  const double u1 = uniform(), u2 = 2 * M_PI * uniform(), u3 = 2 * M_PI * uniform();
  const double x = std::sqrt(1 - u1) * std::sin(u2), y = std::sqrt(1 - u1) * std::cos(u2);
  const double z = std::sqrt(u1) * std::sin(u3), w = std::sqrt(u1) * std::cos(u3);
  return Mat{{{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
              {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
              {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}}};
}

Point rotate(const Mat& R, const Point& p) {
  Point q{};
  for (int i = 0; i < 3; ++i) q[i] = R[i][0] * p[0] + R[i][1] * p[1] + R[i][2] * p[2];
  return q;
}

void ensure_box_walls(creepdem::StageContext& ctx, const Point& L) {
  struct W {
    const char* name;
    Point point, normal;
  };
  const W walls[] = {{"bottom", {0, 0, 0}, {0, 0, 1}},   {"top", {0, 0, L[2]}, {0, 0, -1}},
                     {"xmin", {0, 0, 0}, {1, 0, 0}},     {"xmax", {L[0], 0, 0}, {-1, 0, 0}},
                     {"ymin", {0, 0, 0}, {0, 1, 0}},     {"ymax", {0, L[1], 0}, {0, -1, 0}}};
  for (const auto& w : walls)
    if (ctx.api->find_wall(ctx.h, w.name) < 0 && ctx.api->add_wall(ctx.h, w.name, w.point.data(), w.normal.data()) < 0)
      throw creepdem::StageError(std::string("add_wall '") + w.name + "': " + ctx.api->last_error(ctx.h));
}

double mean(const std::vector<double>& v) { return v.empty() ? 0 : std::accumulate(v.begin(), v.end(), 0.0) / v.size(); }
double stddev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0.0;
}
std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

struct Clumps {
  static constexpr const char* name = "clumps";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "irregular coarse aggregates (clumps of spheres) placed at random in the box";
  static constexpr const char* reads = "box,coarse_sizes,densities";
  static constexpr const char* writes = "walls,aggregates";
  static constexpr creepdem_param_spec params[] = {
      number_param("members_min", "1", 3, 1, 64, "fewest member spheres per clump"),
      number_param("members_max", "1", 8, 1, 64, "most member spheres per clump"),
      number_param("elongation_min", "1", 0.6, 0.05, 1.0, "smallest b/a of the ellipsoid a shape is drawn in"),
      number_param("elongation_max", "1", 0.9, 0.05, 1.0, "largest b/a"),
      number_param("flatness_min", "1", 0.6, 0.05, 1.0, "smallest c/b of the ellipsoid"),
      number_param("flatness_max", "1", 0.9, 0.05, 1.0, "largest c/b"),
      number_param("max_attempts", "1", 20000, 1, 1e9, "random positions tried per clump before giving up"),
      number_param("cell_order_from", "1", 20000, 0, 1e12,
                   "member spheres from which the clumps go to the engine in cell order of their centres, not in "
                   "the order of the diameters (a speed-up of large specimens; 0: always)"),
  };

  static void run(creepdem::StageContext& ctx) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const auto box = ctx.array("box");
    const auto diam = ctx.array("coarse_diameters");
    const double rho_a = ctx.array("densities").at(0);
    if (box.size() != 3) throw creepdem::StageError("'box' must hold [lx, ly, lz]");
    const Point L{box[0], box[1], box[2]};
    ShapeRanges ranges;
    ranges.members_min = int(ctx.number("members_min")), ranges.members_max = int(ctx.number("members_max"));
    ranges.elongation_min = ctx.number("elongation_min"), ranges.elongation_max = ctx.number("elongation_max");
    ranges.flatness_min = ctx.number("flatness_min"), ranges.flatness_max = ctx.number("flatness_max");
    if (ranges.members_max < ranges.members_min || ranges.elongation_max < ranges.elongation_min ||
        ranges.flatness_max < ranges.flatness_min)
      throw creepdem::StageError("each *_max parameter must be >= its *_min");
    const auto max_attempts = uint64_t(ctx.number("max_attempts"));
    const auto uniform = [&] { return ctx.uniform(); };

    ensure_box_walls(ctx, L);
    const size_t n = diam.size();
    std::vector<ClumpShape> shapes;
    shapes.reserve(n);
    double rmax = 0;
    for (double d : diam) {
      shapes.push_back(draw_clump_shape(d, ranges, uniform));
      for (double r : shapes.back().radii) rmax = std::max(rmax, r);
    }
    const auto t_shapes = Clock::now();

    // Random sequential addition, largest first (the big ones are the hard ones to fit).
    std::vector<size_t> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return diam[a] > diam[b]; });
    SphereGrid grid(L, 2 * rmax);
    std::vector<std::vector<Point>> placed(n);
    double v_placed = 0, v_total = 0;
    for (const auto& s : shapes) v_total += s.union_volume;
    uint64_t attempts_total = 0;
    for (size_t k = 0; k < n; ++k) {
      const size_t c = order[k];
      const ClumpShape& s = shapes[c];
      bool ok = false;
      for (uint64_t attempt = 0; attempt < max_attempts && !ok; ++attempt) {
        ++attempts_total;
        const Mat R = random_rotation(uniform);
        std::vector<Point> arm(s.radii.size());
        Point lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        for (size_t m = 0; m < arm.size(); ++m) {
          arm[m] = rotate(R, s.centres[m]);
          for (int a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], arm[m][a] - s.radii[m]), hi[a] = std::max(hi[a], arm[m][a] + s.radii[m]);
        }
        Point x;
        for (int a = 0; a < 3; ++a) {
          const double span = L[a] - (hi[a] - lo[a]);
          if (span <= 0) throw creepdem::StageError("a coarse aggregate of " + g(diam[c] * 1e3) + " mm does not fit the box");
          x[a] = -lo[a] + uniform() * span;
        }
        std::vector<Point> world(arm.size());
        ok = true;
        for (size_t m = 0; m < arm.size() && ok; ++m) {
          for (int a = 0; a < 3; ++a) world[m][a] = x[a] + arm[m][a];
          ok = !grid.overlaps(world[m], s.radii[m]);
        }
        if (ok) placed[c] = world;
      }
      if (!ok)
        throw creepdem::StageError(
            "could not place coarse aggregate " + std::to_string(k + 1) + " of " + std::to_string(n) + " (" +
            g(diam[c] * 1e3) + " mm) after " + std::to_string(max_attempts) + " random positions; the clumps " +
            "placed so far fill " + g(100 * v_placed / (L[0] * L[1] * L[2])) + "% of the box, the target is " +
            g(100 * v_total / (L[0] * L[1] * L[2])) + "%. Random sequential addition jams near 30-35% for such " +
            "shapes: lower the coarse content, enlarge the box or raise max_attempts");
      for (size_t m = 0; m < placed[c].size(); ++m) grid.insert(placed[c][m], s.radii[m]);
      v_placed += s.union_volume;
      if ((k & 255) == 0) {
        ctx.progress(0.5 * double(k) / double(n), "placing clumps");
        if (ctx.api->interrupted(ctx.h)) throw creepdem::StageError("interrupted");
      }
    }
    const auto t_placed = Clock::now();

    // Into the engine in the order of the blackboard's diameters, which is random in space; from
    // cell_order_from member spheres on, in cell order of the clumps' centres instead (cell_order: clumps close in
    // space get close indices; cells of the largest member's diameter). Below it the arrays fit the caches
    // anyway (bench/README.md), and the specimen stays the one it was before the cell order existed.
    // "clump_diameters" gives each engine clump's diameter, in engine order.
    size_t members_total = 0;
    for (const auto& shape : shapes) members_total += shape.radii.size();
    std::vector<size_t> engine_order(n);
    std::iota(engine_order.begin(), engine_order.end(), 0);
    if (double(members_total) >= ctx.number("cell_order_from")) {
      std::vector<Point> centre(n, Point{0, 0, 0});
      for (size_t c = 0; c < n; ++c) {
        for (const Point& x : placed[c])
          for (int a = 0; a < 3; ++a) centre[c][a] += x[a] / double(placed[c].size());
      }
      engine_order = cell_order(centre, L, 2 * rmax);
    }
    std::vector<double> clump_diameters(n);
    const int32_t first = int32_t(ctx.api->clump_count(ctx.h));
    std::vector<int32_t> ids;
    for (size_t e = 0; e < n; ++e) {
      const size_t c = engine_order[e];
      clump_diameters[e] = diam[c];
      ids.clear();
      for (size_t m = 0; m < placed[c].size(); ++m) {
        const int32_t id = ctx.api->add_sphere(ctx.h, placed[c][m].data(), shapes[c].radii[m], rho_a, 0,
                                               first + int32_t(e));
        if (id < 0) throw creepdem::StageError(std::string("add_sphere: ") + ctx.api->last_error(ctx.h));
        ids.push_back(id);
      }
      if (ctx.api->add_clump(ctx.h, ids.data(), ids.size(), rho_a) < 0)
        throw creepdem::StageError(std::string("add_clump: ") + ctx.api->last_error(ctx.h));
      if ((e & 255) == 0) {
        ctx.progress(0.5 + 0.5 * double(e) / double(n), "building clumps");
        if (ctx.api->interrupted(ctx.h)) throw creepdem::StageError("interrupted");
      }
    }
    const auto t_engine = Clock::now();
    ctx.set_array("clump_diameters", clump_diameters);

    // Shape statistics of what was made, and the volume the engine integrated.
    std::vector<double> elong, flat, members;
    for (const auto& s : shapes) elong.push_back(s.elongation), flat.push_back(s.flatness), members.push_back(s.radii.size());
    const double* mass = ctx.api->masses(ctx.h);
    const int32_t* clump = ctx.api->clump_ids(ctx.h);
    double engine_mass = 0;
    for (size_t p = 0, np = ctx.api->particle_count(ctx.h); p < np; ++p)
      if (clump[p] >= first) engine_mass += mass[p];
    const double v_box = L[0] * L[1] * L[2];
    ctx.set_result("coarse_count", double(n));
    ctx.set_result("clump_member_count", double(members_total));
    ctx.set_result("members_per_clump_mean", mean(members));
    ctx.set_result("elongation_mean", mean(elong));
    ctx.set_result("elongation_std", stddev(elong));
    ctx.set_result("flatness_mean", mean(flat));
    ctx.set_result("flatness_std", stddev(flat));
    ctx.set_result("coarse_volume_fraction", v_total / v_box);
    ctx.set_result("coarse_volume_fraction_engine", engine_mass / rho_a / v_box);
    ctx.set_result("clump_attempts_per_clump_mean", n ? double(attempts_total) / double(n) : 0.0);
    const auto sec = [](auto a, auto b) { return g(std::chrono::duration<double>(b - a).count()); };
    ctx.log("clumps: " + std::to_string(n) + " clumps, " + std::to_string(members_total) + " spheres; shapes " +
            sec(t0, t_shapes) + " s, placement " + sec(t_shapes, t_placed) + " s, engine clumps (mass properties) " +
            sec(t_placed, t_engine) + " s");
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(Clumps)
