// Draws the volume-equivalent diameters of the coarse aggregates so that their mass reproduces the
// gradation table between d_min and d_max. Header-only, no engine types.
//
// Within each band between consecutive sieves (d_min and d_max count as band edges) the mass is taken as
// uniform in log d, the same assumption the table's log-linear interpolation makes. Uniform mass per log d
// means a number density dN/d(ln d) proportional to d^-3, so a diameter is drawn by inverting its CDF:
//   F(d) = (lo^-3 - d^-3) / (lo^-3 - hi^-3)   =>   d = (lo^-3 - U (lo^-3 - hi^-3))^(-1/3).
// Each band is drawn until its mass matches the band's share of the aggregate mass; the last particle is kept
// only when that brings the band's mass closer to its target (the error is at most half a particle).
#pragma once

#include "sieve_table.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace creepdem::specimen {

struct CoarseBand {
  double lo, hi;        // m
  double target_mass;   // kg
  double drawn_mass = 0;
  size_t count = 0;
};

struct CoarseDraw {
  std::vector<double> diameters;  // m, in drawing order (band by band, smallest band first)
  std::vector<CoarseBand> bands;
  double mass() const {
    double m = 0;
    for (const auto& b : bands) m += b.drawn_mass;
    return m;
  }
};

// `uniform` returns numbers in [0, 1). `aggregate_mass` is the total aggregate mass of the specimen, kg.
template <class Uniform>
CoarseDraw draw_coarse_diameters(const SieveTable& table, double d_min, double d_max, double aggregate_mass,
                                 double rho_aggregate, Uniform&& uniform) {
  if (!(d_min > 0) || !(d_max > d_min)) throw std::invalid_argument("the coarse range needs 0 < d_min < d_max");
  std::vector<double> edges{d_min};
  for (const auto& s : table.sieves)
    if (s.size_m > d_min * (1 + 1e-9) && s.size_m < d_max * (1 - 1e-9)) edges.push_back(s.size_m);
  edges.push_back(d_max);
  CoarseDraw out;
  for (size_t k = 0; k + 1 < edges.size(); ++k) {
    CoarseBand b{edges[k], edges[k + 1], aggregate_mass * (table.passing(edges[k + 1]) - table.passing(edges[k]))};
    const double a3 = std::pow(b.lo, -3.0), span = a3 - std::pow(b.hi, -3.0);
    while (b.drawn_mass < b.target_mass) {
      const double d = std::pow(a3 - uniform() * span, -1.0 / 3.0);
      const double m = rho_aggregate * M_PI / 6.0 * d * d * d;
      // Keep the particle only when it brings the band closer to its target mass.
      if (b.drawn_mass + m - b.target_mass > b.target_mass - b.drawn_mass) break;
      out.diameters.push_back(d);
      b.drawn_mass += m;
      ++b.count;
    }
    out.bands.push_back(b);
  }
  return out;
}

}  // namespace creepdem::specimen
