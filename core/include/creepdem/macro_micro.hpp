// Macro (continuum) to micro (contact) parameter conversions of Ye et al. 2020, Eqs. 1 and 2, and the
// paper's Table 2 (Burger's parameters of the asphalt mortar from three-point bending creep tests).
//
// SI throughout: moduli in Pa, viscosities in Pa*s, L in m; springs come out in N/m, dashpots in N*s/m.
// The paper's L is the "particle thickness", the beam length between two sphere centres (1 mm).
#pragma once
#include <creepdem/plugin_loader.hpp>

namespace creepdem {

// A Burger's body: Maxwell E1 (Pa), eta1 (Pa*s) in series with Kelvin E2 (Pa), eta2 (Pa*s).
struct BurgersMacro {
  double E1 = 0, E2 = 0, eta1 = 0, eta2 = 0;
};

// Contact parameters of the `burgers` plugin: m = Maxwell, k = Kelvin, n = normal, s = shear.
struct BurgersMicro {
  double k_mn = 0, c_mn = 0, k_kn = 0, c_kn = 0;  // N/m, N*s/m
  double k_ms = 0, c_ms = 0, k_ks = 0, c_ks = 0;  // N/m, N*s/m
};

// Contact parameters of the `linear` plugin.
struct LinearMicro {
  double k_n = 0, k_s = 0;  // N/m
};

// Constants the paper gives or implies.
constexpr double kPaperBeamLength = 1e-3;        // L = 1 mm
constexpr double kPaperAggregateModulus = 55e9;  // E of the coarse aggregate, Pa
constexpr double kPaperAggregatePoisson = 0.25;  // nu of the coarse aggregate
constexpr double kPaperMortarPoisson = 0.5;      // nu of the mortar: not printed; Table 3's mortar shear
                                                 // springs follow from Eq. 1 with 0.5
constexpr double kPaperFriction = 0.7;           // mortar contacts

// Eq. 1, mortar-mortar: k_mn = 2 E1 L, c_mn = 2 eta1 L, k_kn = 2 E2 L, c_kn = 2 eta2 L,
// k_ms = E1 L/(1+nu), c_ms = eta1 L/(1+nu), k_ks = E2 L/(1+nu), c_ks = eta2 L/(1+nu).
BurgersMicro mortar_mortar_micro(const BurgersMacro& m, double nu, double L);

// Eq. 2, aggregate-mortar, exactly as printed: k_mn = 2 E E1 L/(E + E1), k_ms = 2 G E1 L/(G (1+nu) + E1)
// with G = E/(2 (1 + nu_agg)) the aggregate's shear modulus; every other entry as in Eq. 1.
// `nu` is the Poisson's ratio in Eq. 2's (1 + nu) factors. The paper names only the aggregate's (0.25)
// next to Eq. 2, and Table 3's aggregate-mortar k_ks (0.57 N/mm = E2 L/(1+nu) with nu ~ 0.24) fits
// nu = nu_agg, not the mortar's 0.5 (0.47 N/mm); so the paper's reading is nu = nu_agg. Physically the
// (1 + nu) next to E1 converts the mortar's modulus to its shear modulus, which would call for the
// mortar's nu: pass kPaperMortarPoisson to get that reading.
BurgersMicro aggregate_mortar_micro(const BurgersMacro& m, double E_agg, double nu_agg, double nu, double L);

// Aggregate-aggregate (elastic) contact in Eq. 1's form with E1 -> E: k_n = 2 E L, k_s = E L/(1+nu)
// (= k_n / (2 (1+nu)), the ratio G/E of an isotropic solid). Eq. 1's Maxwell spring is the contact's
// instantaneous elastic response, which is all an aggregate-aggregate contact has. (Eq. 2's series
// reading, 2 E_a L in series with 2 E_b L, would give E L instead, i.e. Eqs. 1 and 2 disagree by 2 for
// equal moduli; we follow Eq. 1 because the aggregate phase is meshed with the same L.)
LinearMicro aggregate_aggregate_linear(double E, double nu, double L);

// Table 2: the mortar's Burger's parameters at 25, 40 or 60 C (printed in MPa and MPa*s; returned in SI).
// Throws creepdem::Error for any other temperature.
BurgersMacro table2(double temperature_c);

// The `burgers` plugin's parameter map for these springs and dashpots plus a friction coefficient.
ParamMap burgers_params(const BurgersMicro& micro, double friction = kPaperFriction);

}  // namespace creepdem
