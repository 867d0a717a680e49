// The loading stage on a small bonded block of mortar spheres (FCC lattice, 8 x 8 x 3 cells = 768 spheres of
// 1 mm, 6 layers), Burger's contacts from Table 2 at 40 C, under 0.6 MPa:
//  - the platen stress stays within 2% of the target through the hold (every step after the ramp);
//  - the creep curve has a Burger's shape: the least-squares fit has R^2 > 0.999, and its retardation time and
//    eta1/E2 are the mortar's: every contact's Maxwell and Kelvin bodies share Table 2's time constants, so a
//    linear network of them creeps with exactly those (the elastic platen contacts only add to 1/E1);
//  - the same with the dynamic (explicit, mass-scaled) integrator, whose inertia guard stays quiet here.
// Run sizes: 10 s ramp, 1500 s hold (2.3 retardation times); quasi-static 5 s steps; dynamic 0.25 s steps.
// The platens have contact_assignment's default friction 0.5 (the quasi-static solver does not converge with the
// lateral rigid-body modes frictionless platens leave).
#define BOOST_TEST_MODULE stage_loading
#include <boost/test/unit_test.hpp>

#include <cmath>

#include "test_stage_lattice_block.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

constexpr double kStress = 0.6e6, kRamp = 10.0, kHold = 1500.0;
const double kTauMortar = 4.57e11 / 705.477e6, kEta1OverE2 = 2.52e12 / 705.477e6;  // Table 2, 40 C

struct CreepRun {
  creepdem::StageHost host;
  explicit CreepRun(const creepdem::ParamMap& loading)
      : host(test_stage::registry(), 7, 40.0, test_stage::out_dir("stage_loading")) {
    test_block::fcc_block(host, 8, 8, 3);
    test_stage::run(host, "contact_assignment");
    creepdem::ParamMap p{{"stress", num(kStress)}, {"ramp_time", num(kRamp)}, {"duration", num(kHold)},
                         {"output_interval", num(10.0)}};
    for (const auto& [k, v] : loading) p[k] = v;
    test_stage::run(host, "loading", p);
    test_stage::run(host, "postprocess");
    BOOST_TEST_MESSAGE("R^2 " << result(host, "burgers_fit_r2") << ", tau " << result(host, "burgers_fit_retardation_time_s")
                              << " s, eta1/E2 " << result(host, "burgers_fit_eta1_pa_s") / result(host, "burgers_fit_E2_pa")
                              << " s, E1 " << result(host, "burgers_fit_E1_pa") << " Pa, platen deviation max "
                              << result(host, "servo_max_rel_deviation_hold") << ", imbalance "
                              << result(host, "platen_force_imbalance_max"));
  }
};

const CreepRun& quasi_static_run() {
  static const CreepRun run({});
  return run;
}

const CreepRun& dynamic_run() {
  static const CreepRun run({{"integrator", txt("dynamic")}, {"dt", num(0.25)}});
  return run;
}

void check_burgers_shape(const CreepRun& r) {
  BOOST_TEST(result(r.host, "burgers_fit_r2") > 0.999);
  BOOST_TEST(result(r.host, "burgers_fit_retardation_time_s") == kTauMortar, boost::test_tools::tolerance(0.03));
  const double eta1_over_E2 = result(r.host, "burgers_fit_eta1_pa_s") / result(r.host, "burgers_fit_E2_pa");
  BOOST_TEST(eta1_over_E2 == kEta1OverE2, boost::test_tools::tolerance(0.05));
}

}  // namespace

BOOST_AUTO_TEST_CASE(platen_stress_stays_within_two_percent_through_the_hold) {
  const auto& r = quasi_static_run();
  BOOST_TEST(result(r.host, "servo_max_rel_deviation_hold") < 0.02);
  // The strain is compressive and creeps: at the end of the hold more than twice what it was after the ramp.
  const auto& t = r.host.arrays.at("creep_time_s");
  const auto& e = r.host.arrays.at("creep_strain");
  size_t after_ramp = 0;
  while (t[after_ramp] < kRamp - 1e-9) ++after_ramp;
  BOOST_TEST(e[after_ramp] > 0.0);
  BOOST_TEST(e.back() > 2.0 * e[after_ramp]);
  // One curve row per sample, at the target stress once loaded.
  BOOST_TEST(r.host.curves.size() == t.size());
  BOOST_TEST(r.host.curves.back().stress_mpa == 0.6, boost::test_tools::tolerance(0.02));
  BOOST_TEST(r.host.curves.back().temperature_c == 40.0);
}

BOOST_AUTO_TEST_CASE(bonded_block_creeps_with_a_burgers_curve) {
  const auto& r = quasi_static_run();
  BOOST_TEST_MESSAGE("quasi-static: " << result(r.host, "quasi_static_steps") << " steps, CG iterations mean "
                                      << result(r.host, "quasi_static_cg_iterations_mean") << " max "
                                      << result(r.host, "quasi_static_cg_iterations_max") << ", residual max "
                                      << result(r.host, "quasi_static_residual_max_n") << " N");
  check_burgers_shape(r);
}

BOOST_AUTO_TEST_CASE(dynamic_mass_scaled_run_agrees_and_its_inertia_is_small) {
  const auto& r = dynamic_run();
  BOOST_TEST_MESSAGE("dynamic: mass scale ramp " << result(r.host, "mass_scale_ramp") << ", hold "
                                                 << result(r.host, "mass_scale_hold") << ", KE/SE max "
                                                 << result(r.host, "kinetic_to_stored_energy_max"));
  BOOST_TEST(result(r.host, "servo_max_rel_deviation_hold") < 0.02);
  check_burgers_shape(r);
  BOOST_TEST(result(r.host, "kinetic_to_stored_energy_max") < 1e-3);
  BOOST_TEST(result(r.host, "inertia_warning") == 0.0);
  // Both integrators describe the same specimen: the strains at the end of the hold agree.
  BOOST_TEST(result(r.host, "strain_end_of_hold") == result(quasi_static_run().host, "strain_end_of_hold"),
             boost::test_tools::tolerance(0.03));
}
