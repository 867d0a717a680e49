// Eq. 1 and Eq. 2 of Ye et al. 2020 (sections 1.2 and 1.3): macro Burger's parameters -> contact springs and
// dashpots. The pure math, no engine types.
//
// Why a copy: core/include/creepdem/macro_micro.hpp has the same equations but is compiled into the engine
// (core/src/macro_micro.cpp) and includes plugin_loader.hpp; a plugin cannot link the core library. The
// audit needs the equations as printed plus two variants (below), which this header keeps side by side.
//
// SI: E in Pa, eta in Pa*s, L in m -> k in N/m, c in N*s/m. (The paper's MPa x mm gives N/mm.)
//
// Eq. 1, mortar-mortar (nu: the mortar's Poisson's ratio, not printed in the paper):
//   k_mn = 2 E1 L,         c_mn = 2 eta1 L,         k_kn = 2 E2 L,         c_kn = 2 eta2 L,
//   k_ms = E1 L/(1+nu),    c_ms = eta1 L/(1+nu),    k_ks = E2 L/(1+nu),    c_ks = eta2 L/(1+nu).
// Eq. 2, aggregate-mortar (E, G: the aggregate's moduli; the paper gives E = 55 GPa and nu = 0.25, so
// G = E / (2 (1 + 0.25)) = 22 GPa; nu in the (1+nu) factors is not named in the paper):
//   k_mn = 2 E E1 L/(E + E1),   k_ms = 2 G E1 L/(G (1+nu) + E1),   all other six entries as in Eq. 1.
// Variant "eq2_rigid": Eq. 2 in the limit of a rigid aggregate (E, G -> infinity):
//   k_mn = 2 E1 L, k_ms = 2 E1 L/(1+nu) (note: twice Eq. 1's k_ms, because Eq. 2's k_ms carries a factor 2
//   that Eq. 1's does not).
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace creepdem::eq12 {

struct Macro {
  double E1, E2, eta1, eta2;  // Pa, Pa, Pa*s, Pa*s
};

// The eight entries in a fixed order; names as in the paper without Table 3's "i" suffix.
enum Entry { k_mn, c_mn, k_kn, c_kn, k_ms, c_ms, k_ks, c_ks, kEntryCount };
inline const char* entry_name(int e) {
  static const char* n[kEntryCount] = {"k_mn", "c_mn", "k_kn", "c_kn", "k_ms", "c_ms", "k_ks", "c_ks"};
  return n[e];
}
inline bool is_spring(int e) { return e == k_mn || e == k_kn || e == k_ms || e == k_ks; }
inline bool is_shear(int e) { return e >= k_ms; }
// The normal entry a shear entry is the (1+nu)-scaled partner of (k_ms -> k_mn, ...).
inline int normal_partner(int e) { return is_shear(e) ? e - 4 : e; }

using Micro = std::array<double, kEntryCount>;

inline Micro eq1(const Macro& m, double nu, double L) {
  const double s = L / (1.0 + nu);
  return {2 * m.E1 * L, 2 * m.eta1 * L, 2 * m.E2 * L, 2 * m.eta2 * L, m.E1 * s, m.eta1 * s, m.E2 * s, m.eta2 * s};
}

inline Micro eq2(const Macro& m, double E_agg, double nu_agg, double nu, double L) {
  const double G = E_agg / (2.0 * (1.0 + nu_agg));
  Micro x = eq1(m, nu, L);
  x[k_mn] = 2 * E_agg * m.E1 / (E_agg + m.E1) * L;
  x[k_ms] = 2 * G * m.E1 / (G * (1.0 + nu) + m.E1) * L;
  return x;
}

inline Micro eq2_rigid(const Macro& m, double nu, double L) {
  Micro x = eq1(m, nu, L);
  x[k_mn] = 2 * m.E1 * L;
  x[k_ms] = 2 * m.E1 * L / (1.0 + nu);
  return x;
}

}  // namespace creepdem::eq12
