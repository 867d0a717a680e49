// Macro -> micro conversion of the Burger's model (Ye et al. 2020, section 1), the pure math.
//
// INTERIM COPY of core/include/creepdem/macro_micro.hpp (same equations and readings): that one is compiled
// into the engine (macro_micro.cpp) and includes plugin_loader.hpp, so a plugin cannot use it through the
// ABI. Once it is header-only and free of engine types, include it instead and delete this file.
// Nothing here touches the engine.
//
// Table 2 (three-point bending creep of the mortar, fitted Burger's parameters) in SI: E in Pa (the paper's
// MPa x 1e6), eta in Pa*s (MPa*s x 1e6).
//
// Eq. 1, mortar-mortar, with L the mortar sphere diameter ("particle thickness", 1 mm in the paper) and nu
// the mortar's Poisson's ratio:
//   k_mn = 2 E1 L,  c_mn = 2 eta1 L,  k_kn = 2 E2 L,  c_kn = 2 eta2 L,
//   k_ms = E1 L/(1+nu), c_ms = eta1 L/(1+nu), k_ks = E2 L/(1+nu), c_ks = eta2 L/(1+nu).
// In SI, E [Pa] x L [m] gives N/m and eta [Pa*s] x L [m] gives N*s/m (Table 3's printed units do not follow).
// Table 3's shear entries (0.73, 0.47 against normal 2.20, 1.42) are reproduced with nu = 0.5.
//
// Eq. 2, aggregate-mortar (a spring for the aggregate, E and G, in series with the mortar's Maxwell spring):
//   k_mn = 2 E E1 L/(E + E1),  k_ms = 2 G E1 L/(G (1+nu) + E1),   the other six entries as Eq. 1 with nu,
// G = E / (2 (1 + nu_aggregate)). Which nu Eq. 2 means is not printed: Table 3's aggregate-mortar k_ks
// (0.57 N/mm = E2 L/(1+nu) with nu ~ 0.24) points to the aggregate's 0.25, which is the default reading here
// and in core/include/creepdem/macro_micro.hpp; the mortar's 0.5 is the other reading.
// Note, as printed: for E -> infinity k_mn -> 2 E1 L (Eq. 1's value) but k_ms -> 2 E1 L/(1+nu), twice Eq. 1's;
// Table 3 (1.76 vs 0.73) follows the printed form, so we do too.
//
// Elastic (linear) contacts, e.g. aggregate-aggregate: the same beam convention as Eq. 1,
//   k_n = 2 E L, k_s = E L/(1+nu)   (E, nu of the material; for a series pair use the series moduli).
#pragma once

#include <cmath>
#include <optional>

namespace creepdem::micro {

struct BurgersMacro {
  double E1, E2;      // Pa: Maxwell and Kelvin moduli
  double eta1, eta2;  // Pa*s: Maxwell and Kelvin viscosities
};

struct BurgersMicro {
  double k_mn, c_mn, k_kn, c_kn;  // normal: N/m, N*s/m
  double k_ms, c_ms, k_ks, c_ks;  // shear:  N/m, N*s/m
};

// Table 2 at 25, 40, 60 deg C; nullopt at any other temperature (no interpolation: the paper gives none).
inline std::optional<BurgersMacro> table2(double temperature_c) {
  struct Row {
    double t, E1, E2, eta1, eta2;
  };
  static constexpr Row rows[] = {
      {25.0, 1761.43e6, 1315.283e6, 4.03e12, 5.61e11},
      {40.0, 1105.924e6, 705.477e6, 2.52e12, 4.57e11},
      {60.0, 745.94e6, 480.807e6, 1.94e12, 3.24e11},
  };
  for (const auto& r : rows)
    if (std::abs(temperature_c - r.t) < 1e-6) return BurgersMacro{r.E1, r.E2, r.eta1, r.eta2};
  return std::nullopt;
}

// Eq. 1.
inline BurgersMicro mortar_mortar(const BurgersMacro& m, double L, double nu) {
  const double s = L / (1.0 + nu);
  return {2 * m.E1 * L, 2 * m.eta1 * L, 2 * m.E2 * L, 2 * m.eta2 * L, m.E1 * s, m.eta1 * s, m.E2 * s, m.eta2 * s};
}

// Eq. 2 (E_agg, nu_agg: the aggregate's Young's modulus and Poisson's ratio; nu: the one in Eq. 2's (1+nu)).
inline BurgersMicro aggregate_mortar(const BurgersMacro& m, double L, double nu, double E_agg, double nu_agg) {
  const double G = E_agg / (2.0 * (1.0 + nu_agg));
  BurgersMicro b = mortar_mortar(m, L, nu);
  b.k_mn = 2 * E_agg * m.E1 / (E_agg + m.E1) * L;
  b.k_ms = 2 * G * m.E1 / (G * (1.0 + nu) + m.E1) * L;
  return b;
}

inline double shear_modulus(double E, double nu) { return E / (2.0 * (1.0 + nu)); }

// Linear elastic contact of a material (E, nu) in the beam convention of Eq. 1.
struct LinearMicro {
  double k_n, k_s;  // N/m
};
inline LinearMicro elastic(double E, double nu, double L) { return {2 * E * L, E * L / (1.0 + nu)}; }

}  // namespace creepdem::micro
