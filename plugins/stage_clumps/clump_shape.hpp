// Random irregular aggregate shapes as unions of overlapping spheres. Header-only, no engine types.
//
// A shape is drawn inside a random ellipsoid with semi-axes a >= b >= c (a = 1 before scaling), where the
// ellipsoid's elongation b/a and flatness c/b are uniform in the given ranges. Member 0 sits at the centre
// with radius c (the ellipsoid's inscribed sphere); members 1-4 sit near the ends of the two longer axes in
// the order +a, +-b, -a, -+b (at 40-70% of a, 30-60% of b, with a small sideways offset) so the body spans
// the ellipsoid's length and width (a 3-member clump is an irregular "L"); any further members sit at random
// points within 60% of the ellipsoid (further out they would be tiny spheres that only add contact spikes).
// Every member is the largest sphere around its centre that stays inside the ellipsoid (radius = distance
// to the surface), so the union is a lumpy body inscribed in the ellipsoid, touching it at each member.
// The shape is then scaled so that the volume of the union (not the sum of the member volumes) equals that
// of the volume-equivalent sphere of diameter d.
//
// The shape actually made is measured by its extents along the ellipsoid axes, L >= I >= S:
// elongation = I / L and flatness = S / I (Zingg's ratios); these are what the clumps stage reports.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace creepdem::specimen {

using Point = std::array<double, 3>;

struct ShapeRanges {
  int members_min = 3, members_max = 8;
  double elongation_min = 0.6, elongation_max = 0.9;  // b/a of the ellipsoid
  double flatness_min = 0.6, flatness_max = 0.9;      // c/b of the ellipsoid
};

struct ClumpShape {
  std::vector<Point> centres;  // body frame, m, about the ellipsoid centre
  std::vector<double> radii;   // m
  double union_volume = 0;     // m^3, after scaling
  double elongation = 0, flatness = 0;  // measured I/L and S/I of the union
};

// Distance from a point inside the ellipsoid with semi-axes e (any order) to its surface: the closest
// surface point x satisfies x_i = e_i^2 y_i / (t + e_i^2) with t the root of
// sum (e_i y_i / (t + e_i^2))^2 = 1 in (-e_min^2, 0) (Eberly, "Distance from a point to an ellipsoid"),
// found by bisection. Never smaller than the inscribed-sphere bound e_min (1 - |y / e|).
inline double distance_to_ellipsoid_surface(const Point& y_in, const Point& e) {
  Point y;
  for (int k = 0; k < 3; ++k) y[k] = std::max(std::abs(y_in[k]), 1e-15 * e[k]);  // first octant, off the planes
  const double emin = std::min({e[0], e[1], e[2]});
  double rho2 = 0;
  for (int k = 0; k < 3; ++k) rho2 += (y[k] / e[k]) * (y[k] / e[k]);
  const double lower_bound = emin * std::max(0.0, 1.0 - std::sqrt(rho2));
  if (rho2 >= 1.0) return 0.0;
  auto f = [&](double t) {
    double s = 0;
    for (int k = 0; k < 3; ++k) {
      const double q = e[k] * y[k] / (t + e[k] * e[k]);
      s += q * q;
    }
    return s - 1.0;
  };
  double lo = -emin * emin, hi = 0.0;  // f(lo+) > 0 > f(0)
  for (int it = 0; it < 200 && hi - lo > 1e-16 * emin * emin; ++it) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0 ? lo : hi) = mid;
  }
  const double t = 0.5 * (lo + hi);
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double x = e[k] * e[k] * y[k] / (t + e[k] * e[k]);
    d2 += (x - y[k]) * (x - y[k]);
  }
  return std::max(std::sqrt(d2), lower_bound);
}

// Volume of a union of spheres: exact along z (merged chord intervals), midpoint rule over an n x n grid of
// columns in x-y. The relative error is below 1e-3 at n = 40 (two-sphere lens test: 7e-4).
inline double union_volume(const std::vector<Point>& c, const std::vector<double>& r, int n = 40) {
  double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
  for (size_t s = 0; s < c.size(); ++s)
    for (int k = 0; k < 2; ++k) lo[k] = std::min(lo[k], c[s][k] - r[s]), hi[k] = std::max(hi[k], c[s][k] + r[s]);
  const double hx = (hi[0] - lo[0]) / n, hy = (hi[1] - lo[1]) / n;
  std::vector<std::pair<double, double>> iv;
  double vol = 0;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double x = lo[0] + (a + 0.5) * hx, y = lo[1] + (b + 0.5) * hy;
      iv.clear();
      for (size_t s = 0; s < c.size(); ++s) {
        const double h2 = r[s] * r[s] - (x - c[s][0]) * (x - c[s][0]) - (y - c[s][1]) * (y - c[s][1]);
        if (h2 > 0) iv.emplace_back(c[s][2] - std::sqrt(h2), c[s][2] + std::sqrt(h2));
      }
      if (iv.empty()) continue;
      std::sort(iv.begin(), iv.end());
      double len = 0, start = iv[0].first, end = iv[0].second;
      for (size_t k = 1; k < iv.size(); ++k) {
        if (iv[k].first > end) {
          len += end - start;
          start = iv[k].first;
        }
        end = std::max(end, iv[k].second);
      }
      len += end - start;
      vol += len;
    }
  return vol * hx * hy;
}

// Draws one shape of volume-equivalent diameter d. `uniform` returns numbers in [0, 1).
template <class Uniform> ClumpShape draw_clump_shape(double d, const ShapeRanges& g, Uniform&& uniform) {
  if (g.members_min < 1 || g.members_max < g.members_min) throw std::invalid_argument("members_min..members_max");
  const int n = g.members_min + std::min(int(uniform() * (g.members_max - g.members_min + 1)),
                                         g.members_max - g.members_min);
  const double a = 1.0;
  const double b = a * (g.elongation_min + uniform() * (g.elongation_max - g.elongation_min));
  const double c = b * (g.flatness_min + uniform() * (g.flatness_max - g.flatness_min));
  const Point e{a, b, c};
  ClumpShape s;
  s.centres.push_back({0, 0, 0});
  s.radii.push_back(c);
  double b_side = 1.0;
  for (int m = 1; m < n; ++m) {
    // Members 1-4 reach towards the ends of the two longer axes (+a, +-b, -a, -+b), so the union spans the
    // ellipsoid's length and width; the others sit anywhere within 75% of it.
    Point u;  // in the unit ball, scaled by the semi-axes below
    const double jitter0 = 0.2 * (uniform() - 0.5), jitter1 = 0.2 * (uniform() - 0.5);
    if (m == 1 || m == 3) {
      u = {(m == 1 ? 1.0 : -1.0) * (0.4 + 0.3 * uniform()), jitter0, jitter1};
    } else if (m == 2 || m == 4) {
      if (m == 2) b_side = uniform() < 0.5 ? 1.0 : -1.0;
      u = {jitter0, (m == 2 ? b_side : -b_side) * (0.3 + 0.3 * uniform()), jitter1};
    } else {
      do {
        for (auto& x : u) x = 2 * uniform() - 1;
      } while (u[0] * u[0] + u[1] * u[1] + u[2] * u[2] > 0.6 * 0.6);
    }
    const Point p{u[0] * a, u[1] * b, u[2] * c};
    s.centres.push_back(p);
    s.radii.push_back(distance_to_ellipsoid_surface(p, e));
  }
  // Scale: union volume of the unit shape -> volume of the sphere of diameter d.
  const double v_unit = union_volume(s.centres, s.radii);
  const double scale = std::cbrt(M_PI / 6.0 * d * d * d / v_unit);
  for (size_t k = 0; k < s.radii.size(); ++k) {
    for (auto& x : s.centres[k]) x *= scale;
    s.radii[k] *= scale;
  }
  s.union_volume = v_unit * scale * scale * scale;
  // Measured shape: extents along the body axes, sorted L >= I >= S.
  std::array<double, 3> ext{};
  for (int k = 0; k < 3; ++k) {
    double lo = 1e300, hi = -1e300;
    for (size_t m = 0; m < s.radii.size(); ++m)
      lo = std::min(lo, s.centres[m][k] - s.radii[m]), hi = std::max(hi, s.centres[m][k] + s.radii[m]);
    ext[k] = hi - lo;
  }
  std::sort(ext.begin(), ext.end(), [](double x, double y) { return x > y; });
  s.elongation = ext[1] / ext[0];
  s.flatness = ext[2] / ext[1];
  return s;
}

}  // namespace creepdem::specimen
