// The gradation of a BUILT specimen by mass, to compare with the table the gradation stage aimed at.
// Header-only, no engine types: the air_voids stage reports it and the tests call it with the World's values.
//
// Coarse aggregates are clumps: each one's mass is what the engine integrated for its union of spheres, and
// its sieve size is taken as its volume-equivalent diameter (6 m / (pi rho))^(1/3) (an assumption: a real
// sieve sorts by the intermediate dimension). The fine aggregate (< d_min) is not geometry: it is a share of
// the mortar phase, and the mortar phase is the space left in the box by the clumps and the air voids,
//   fine mass = (V_box (1 - air voids) - V_clumps) * rho_mortar * (fine aggregate mass / mortar mass).
// Only sieves >= d_min are resolved: below d_min all material is one homogenised mortar (spheres of size L
// that are not fine-aggregate particles), so the split between the finer sieves exists only in the mortar's
// composition, never in the specimen's geometry.
#pragma once

#include <cmath>
#include <vector>

namespace creepdem::specimen {

struct BuiltSpecimen {
  std::vector<double> clump_masses;  // kg, one per coarse aggregate
  double rho_aggregate = 0;          // kg/m^3
  double box_volume = 0;             // m^3
  double air_voids = 0;              // fraction of the box volume, as built
  double rho_mortar = 0;             // kg/m^3
  double fine_fraction_of_mortar = 0;  // fine aggregate mass / mortar mass
};

struct GradationPoint {
  double size_m;
  double passing;  // mass fraction passing, 0..1
};

inline double volume_equivalent_diameter(double mass, double rho) { return std::cbrt(6.0 * mass / (M_PI * rho)); }

inline double fine_aggregate_mass(const BuiltSpecimen& s) {
  double v_clumps = 0;
  for (double m : s.clump_masses) v_clumps += m / s.rho_aggregate;
  const double v_mortar = s.box_volume * (1.0 - s.air_voids) - v_clumps;
  return v_mortar * s.rho_mortar * s.fine_fraction_of_mortar;
}

// Passing fraction by mass at each requested sieve (give only resolved sieves, >= d_min).
inline std::vector<GradationPoint> built_gradation(const BuiltSpecimen& s, const std::vector<double>& sieves_m) {
  const double fine = fine_aggregate_mass(s);
  double coarse = 0;
  for (double m : s.clump_masses) coarse += m;
  std::vector<GradationPoint> out;
  for (double sieve : sieves_m) {
    double passing = fine;
    for (double m : s.clump_masses)
      if (volume_equivalent_diameter(m, s.rho_aggregate) <= sieve) passing += m;
    out.push_back({sieve, passing / (fine + coarse)});
  }
  return out;
}

}  // namespace creepdem::specimen
