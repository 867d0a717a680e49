// Macro-to-micro conversions (Eqs. 1 and 2 of Ye et al. 2020) and Table 2, against numbers worked out by
// hand in the paper's own units (MPa = N/mm^2, mm, N/mm, N*s/mm) and converted to SI at the end.
#define BOOST_TEST_MODULE macro_micro
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/macro_micro.hpp>

#include <cmath>

#include "contact_harness.hpp"

namespace tt = boost::test_tools;
using namespace creepdem;

namespace {
constexpr double kNPerMm = 1e3;  // N/mm -> N/m, N*s/mm -> N*s/m
constexpr double kRel = 1e-6;    // the hand values below carry 7 or more significant digits
}  // namespace

BOOST_AUTO_TEST_CASE(table2_in_si) {
  const BurgersMacro t25 = table2(25), t40 = table2(40), t60 = table2(60);
  BOOST_TEST(t25.E1 == 1761.43e6, tt::tolerance(1e-12));
  BOOST_TEST(t25.eta2 == 5.61e11, tt::tolerance(1e-12));
  BOOST_TEST(t40.E1 == 1105.924e6, tt::tolerance(1e-12));
  BOOST_TEST(t40.E2 == 705.477e6, tt::tolerance(1e-12));
  BOOST_TEST(t40.eta1 == 2.52e12, tt::tolerance(1e-12));
  BOOST_TEST(t40.eta2 == 4.57e11, tt::tolerance(1e-12));
  BOOST_TEST(t60.E2 == 480.807e6, tt::tolerance(1e-12));
  BOOST_TEST(t60.eta1 == 1.94e12, tt::tolerance(1e-12));
  // Time constants at 40 C from the physics notes: Maxwell 2279 s, retardation 648 s.
  BOOST_TEST(t40.eta1 / t40.E1 == 2278.6, tt::tolerance(1e-4));
  BOOST_TEST(t40.eta2 / t40.E2 == 647.79, tt::tolerance(1e-4));
  BOOST_CHECK_THROW(table2(30), Error);
}

BOOST_AUTO_TEST_CASE(eq1_mortar_mortar_at_40C) {
  const BurgersMicro c = mortar_mortar_micro(table2(40), 0.5, 1e-3);
  // E1 = 1105.924 N/mm^2, E2 = 705.477, eta1 = 2.52e6 N*s/mm^2, eta2 = 4.57e5; L = 1 mm; 1 + nu = 1.5.
  BOOST_TEST(c.k_mn == 2211.848 * kNPerMm, tt::tolerance(kRel));     // 2 x 1105.924
  BOOST_TEST(c.c_mn == 5.04e6 * kNPerMm, tt::tolerance(kRel));       // 2 x 2.52e6
  BOOST_TEST(c.k_kn == 1410.954 * kNPerMm, tt::tolerance(kRel));     // 2 x 705.477
  BOOST_TEST(c.c_kn == 9.14e5 * kNPerMm, tt::tolerance(kRel));       // 2 x 4.57e5
  BOOST_TEST(c.k_ms == 737.282667 * kNPerMm, tt::tolerance(kRel));   // 1105.924 / 1.5
  BOOST_TEST(c.c_ms == 1.68e6 * kNPerMm, tt::tolerance(kRel));       // 2.52e6 / 1.5
  BOOST_TEST(c.k_ks == 470.318 * kNPerMm, tt::tolerance(kRel));      // 705.477 / 1.5
  BOOST_TEST(c.c_ks == 3.04666667e5 * kNPerMm, tt::tolerance(kRel)); // 4.57e5 / 1.5
  // The physics notes' SI values.
  BOOST_TEST(c.k_mn == 2.212e6, tt::tolerance(1e-3));
  BOOST_TEST(c.c_mn == 5.04e9, tt::tolerance(1e-3));
  // L scales every entry linearly; nu only the shear ones.
  const BurgersMicro c2 = mortar_mortar_micro(table2(40), 0.25, 2e-3);
  BOOST_TEST(c2.k_mn == 2 * c.k_mn, tt::tolerance(1e-12));
  BOOST_TEST(c2.k_ms == 2 * c.k_ms * 1.5 / 1.25, tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(eq1_agrees_with_table3_stiffness_entries) {
  // Table 3 prints k/1000 in N/mm with two decimals (labelled "MPa/m"): 2.20, 0.73, 0.47, 1.42.
  const BurgersMicro c = mortar_mortar_micro(table2(40), 0.5, 1e-3);
  const double to_table = 1.0 / (1000 * kNPerMm);
  BOOST_TEST(std::abs(c.k_mn * to_table - 2.20) <= 0.0125);
  BOOST_TEST(std::abs(c.k_ms * to_table - 0.73) <= 0.0125);
  BOOST_TEST(std::abs(c.k_ks * to_table - 0.47) <= 0.0125);
  BOOST_TEST(std::abs(c.k_kn * to_table - 1.42) <= 0.0125);
}

BOOST_AUTO_TEST_CASE(eq2_aggregate_mortar_at_40C) {
  // E = 55000 N/mm^2, nu_agg = 0.25: G = 55000 / 2.5 = 22000 N/mm^2.
  const BurgersMicro c = aggregate_mortar_micro(table2(40), 55e9, 0.25, 0.25, 1e-3);
  // 2 x 55000 x 1105.924 / (55000 + 1105.924) = 121651640 / 56105.924
  BOOST_TEST(c.k_mn == 2168.24947 * kNPerMm, tt::tolerance(kRel));
  // 2 x 22000 x 1105.924 / (22000 x 1.25 + 1105.924) = 48660656 / 28605.924
  BOOST_TEST(c.k_ms == 1701.06919 * kNPerMm, tt::tolerance(kRel));
  BOOST_TEST(c.c_mn == 5.04e6 * kNPerMm, tt::tolerance(kRel));    // 2 x 2.52e6, as Eq. 1
  BOOST_TEST(c.c_ms == 2.016e6 * kNPerMm, tt::tolerance(kRel));   // 2.52e6 / 1.25
  BOOST_TEST(c.k_kn == 1410.954 * kNPerMm, tt::tolerance(kRel));  // 2 x 705.477
  BOOST_TEST(c.c_kn == 9.14e5 * kNPerMm, tt::tolerance(kRel));    // 2 x 4.57e5
  BOOST_TEST(c.k_ks == 564.3816 * kNPerMm, tt::tolerance(kRel));  // 705.477 / 1.25
  BOOST_TEST(c.c_ks == 3.656e5 * kNPerMm, tt::tolerance(kRel));   // 4.57e5 / 1.25
  // The other reading (the mortar's nu = 0.5 in Eq. 2's 1 + nu): 48660656 / (33000 + 1105.924).
  const BurgersMicro m = aggregate_mortar_micro(table2(40), 55e9, 0.25, 0.5, 1e-3);
  BOOST_TEST(m.k_ms == 1426.75085 * kNPerMm, tt::tolerance(kRel));
  BOOST_TEST(m.k_ks == 470.318 * kNPerMm, tt::tolerance(kRel));
  BOOST_TEST(m.k_mn == c.k_mn, tt::tolerance(1e-14));  // nu does not enter the normal springs
  // Table 3's aggregate-mortar k_ks (0.57) is what nu = nu_agg gives (0.564), not nu = 0.5 (0.470).
  const double to_table = 1.0 / (1000 * kNPerMm);
  BOOST_TEST(std::abs(c.k_ks * to_table - 0.57) < 0.01);
  BOOST_TEST(std::abs(m.k_ks * to_table - 0.57) > 0.09);
  // A stiff aggregate leaves the mortar's spring: E -> infinity gives 2 E1 L (Eq. 1's k_mn).
  const BurgersMicro rigid = aggregate_mortar_micro(table2(40), 1e30, 0.25, 0.25, 1e-3);
  BOOST_TEST(rigid.k_mn == 2211.848 * kNPerMm, tt::tolerance(kRel));
}

BOOST_AUTO_TEST_CASE(aggregate_aggregate_linear_springs) {
  const LinearMicro a = aggregate_aggregate_linear(55e9, 0.25, 1e-3);
  BOOST_TEST(a.k_n == 1.1e5 * kNPerMm, tt::tolerance(1e-12));  // 2 x 55000 N/mm^2 x 1 mm
  BOOST_TEST(a.k_s == 4.4e4 * kNPerMm, tt::tolerance(1e-12));  // 55000 / 1.25
  BOOST_TEST(a.k_s / a.k_n == 1 / (2 * 1.25), tt::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(bad_inputs_are_refused) {
  const BurgersMacro t = table2(40);
  BOOST_CHECK_THROW(mortar_mortar_micro(t, 0.6, 1e-3), Error);
  BOOST_CHECK_THROW(mortar_mortar_micro(t, 0.5, 0.0), Error);
  BOOST_CHECK_THROW(mortar_mortar_micro({-1, t.E2, t.eta1, t.eta2}, 0.5, 1e-3), Error);
  BOOST_CHECK_THROW(aggregate_mortar_micro(t, 0.0, 0.25, 0.25, 1e-3), Error);
  BOOST_CHECK_THROW(aggregate_mortar_micro(t, 55e9, -1.0, 0.25, 1e-3), Error);
  BOOST_CHECK_THROW(aggregate_aggregate_linear(55e9, 0.25, -1e-3), Error);
}

BOOST_AUTO_TEST_CASE(burgers_params_fit_the_plugin_schema) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = mortar_mortar_micro(table2(40), 0.5, 1e-3);
  const auto p = test::resolve(plugin, burgers_params(c));
  const double expect[] = {c.k_mn, c.c_mn, c.k_kn, c.c_kn, c.k_ms, c.c_ms, c.k_ks, c.c_ks, kPaperFriction};
  for (int i = 0; i < 9; ++i) {
    BOOST_TEST_INFO("parameter " << plugin.info().params[i].name);
    BOOST_TEST(p[i] == expect[i], tt::tolerance(1e-15));
  }
}
