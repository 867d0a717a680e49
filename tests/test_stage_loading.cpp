// The loading stage on a small bonded block of mortar spheres (FCC lattice, 8 x 8 x 3 cells = 768 spheres of
// 1 mm, 6 layers), Burger's contacts from Table 2 at 40 C, under 0.6 MPa:
//  - the platen stress stays within 2% of the target through the hold (every step after the ramp);
//  - the creep curve has a Burger's shape: the least-squares fit has R^2 > 0.999, and its retardation time and
//    eta1/E2 are the mortar's: every contact's Maxwell and Kelvin bodies share Table 2's time constants, so a
//    linear network of them creeps with exactly those (the elastic platen contacts only add to 1/E1);
//  - the same with the dynamic (explicit, mass-scaled) integrator, whose inertia guard stays quiet here;
//  - unloading and recovery follow Boltzmann superposition of the Burger's curve fitted to the hold.
// Run sizes: 10 s ramp, 1500 s hold (2.3 retardation times); quasi-static adaptive steps of at most 10 s (20 in
// the ramp, the first in three pieces), and once fixed 10 s steps (170 in all) against the default adaptive ones;
// dynamic 0.25 s steps (~6500 with the ramp and the settling start of the hold), and once growing steps (dt_growth
// 3e-4, ~14,000).
// The platens have contact_assignment's default friction 0.5 (the quasi-static solver does not converge with the
// lateral rigid-body modes frictionless platens leave) and the `linear` law (see CreepRun).
#define BOOST_TEST_MODULE stage_loading
#include <boost/test/unit_test.hpp>

#include <creepdem/quasi_static.hpp>

#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "test_stage_lattice_block.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

constexpr double kStress = 0.6e6, kRamp = 10.0, kHold = 1500.0;
const double kTauMortar = 4.57e11 / 705.477e6, kEta1OverE2 = 2.52e12 / 705.477e6;  // Table 2, 40 C

// How the multigrid solver renews its hierarchies before a solve (QuasiStaticOptions): set up anew for every
// main solve, corrections keeping theirs (the default); refreshed from the solve's K, both; or kept, both.
enum class Hierarchy { set_up, refreshed, kept };

struct CreepRun {
  creepdem::StageHost host;
  explicit CreepRun(const creepdem::ParamMap& loading, bool multigrid = false,
                    Hierarchy hierarchy = Hierarchy::set_up, bool chebyshev = true)
      : host(test_stage::registry(), 7, 40.0, test_stage::out_dir("stage_loading")) {
    creepdem::QuasiStaticOptions& o = host.quasi_static_options;
    if (multigrid) o.multigrid_min_dofs = 0;  // the large specimens' solver, forced
    o.multigrid_refresh_main = o.multigrid_refresh_corrections = hierarchy == Hierarchy::refreshed;
    o.multigrid_setup_every_main_solve = hierarchy != Hierarchy::kept;
    o.multigrid_chebyshev = chebyshev;
    test_block::fcc_block(host, 8, 8, 3);
    // `linear` platens: the lattice block carries no preparation preload (the reason for the default `platen`
    // law), and the quasi-static solver needs the shear stiffness a loaded platen contact has at the first step
    // (a `platen` contact starts at zero force, so its Coulomb cap, and with it the specimen's lateral support,
    // is zero then; see the report).
    test_stage::run(host, "contact_assignment", {{"wall_model", txt("linear")}});
    creepdem::ParamMap p{
        {"stress", num(kStress)}, {"ramp_time", num(kRamp)}, {"duration", num(kHold)}, {"output_interval", num(10.0)}};
    for (const auto& [k, v] : loading) p[k] = v;
    test_stage::run(host, "loading", p);
    test_stage::run(host, "postprocess");
    BOOST_TEST_MESSAGE("R^2 " << result(host, "burgers_fit_r2") << ", tau "
                              << result(host, "burgers_fit_retardation_time_s") << " s, eta1/E2 "
                              << result(host, "burgers_fit_eta1_pa_s") / result(host, "burgers_fit_E2_pa") << " s, E1 "
                              << result(host, "burgers_fit_E1_pa") << " Pa, platen deviation max "
                              << result(host, "servo_max_rel_deviation_hold") << ", imbalance "
                              << result(host, "platen_force_imbalance_max"));
  }
};

const CreepRun& quasi_static_run() {
  static const CreepRun run({{"dt", num(10.0)}});
  return run;
}

// The large specimens' solver forced on the block (main solves with a hierarchy of their own K each).
const CreepRun& multigrid_run() {
  static const CreepRun run({{"dt", num(10.0)}}, true);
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

// Strain of a Burger's body (mixture-level fit) under a piecewise-linear stress history: the sum over the
// ramps of slope x the integral of J(t - s) ds (Boltzmann superposition).
struct Ramp {
  double t0, t1, slope;  // s, s, Pa/s
};
double boltzmann_strain(double E1, double E2, double eta1, double eta2, const std::vector<Ramp>& ramps, double t) {
  const double tau = eta2 / E2;
  auto F = [&](double x) { return x / E1 + x * x / (2 * eta1) + (x + tau * std::exp(-x / tau)) / E2; };  // int J dx
  double e = 0;
  for (const auto& r : ramps)
    if (t > r.t0) e += r.slope * (F(t - r.t0) - F(t - std::min(t, r.t1)));
  return e;
}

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

// ramp_output_interval sets the ramp's sampling alone: 1 s instead of the default ramp_time / 20 gives 10 ramp
// samples instead of 20, the hold's samples and the curve unchanged.
BOOST_AUTO_TEST_CASE(ramp_output_interval_samples_the_ramp_and_leaves_the_curve) {
  const auto& fine = quasi_static_run();
  const CreepRun coarse({{"dt", num(10.0)}, {"ramp_output_interval", num(1.0)}});
  auto ramp_samples = [](const CreepRun& r) {
    size_t n = 0;
    for (double t : r.host.arrays.at("creep_time_s")) n += t > 0 && t <= kRamp + 1e-9;
    return n;
  };
  BOOST_TEST(ramp_samples(fine) == 20u);
  BOOST_TEST(ramp_samples(coarse) == 10u);
  const auto& e_fine = fine.host.arrays.at("creep_strain");
  const auto& e_coarse = coarse.host.arrays.at("creep_strain");
  BOOST_TEST(e_fine.size() == e_coarse.size() + 10);
  BOOST_TEST(e_coarse.back() == e_fine.back(), boost::test_tools::tolerance(1e-6));
}

BOOST_AUTO_TEST_CASE(bonded_block_creeps_with_a_burgers_curve) {
  const auto& r = quasi_static_run();
  BOOST_TEST_MESSAGE("quasi-static: " << result(r.host, "quasi_static_steps") << " steps, CG iterations mean "
                                      << result(r.host, "quasi_static_cg_iterations_mean") << " max "
                                      << result(r.host, "quasi_static_cg_iterations_max") << ", residual max "
                                      << result(r.host, "quasi_static_residual_max_n") << " N");
  check_burgers_shape(r);
}

// Steps set by accuracy (step_tolerance, the default, up to 600 s) against fixed 10 s steps: the same curve
// within 1% of strain at every sample of the fixed run (the adaptive curve interpolated linearly), in far fewer
// steps.
// Largest relative difference in strain between two runs at the samples of `ref` after the ramp (`other`
// interpolated linearly), and how many samples were compared.
std::pair<double, size_t> worst_strain_difference(const CreepRun& ref, const CreepRun& other) {
  const auto& tf = ref.host.arrays.at("creep_time_s");
  const auto& ef = ref.host.arrays.at("creep_strain");
  const auto& ta = other.host.arrays.at("creep_time_s");
  const auto& ea = other.host.arrays.at("creep_strain");
  double worst = 0;
  size_t compared = 0;
  for (size_t k = 0; k < tf.size(); ++k) {
    if (tf[k] <= kRamp + 1e-9) continue;
    size_t m = 1;
    while (m + 1 < ta.size() && ta[m] < tf[k]) ++m;
    const double e = ea[m - 1] + (ea[m] - ea[m - 1]) * (tf[k] - ta[m - 1]) / (ta[m] - ta[m - 1]);
    worst = std::max(worst, std::abs(e - ef[k]) / ef[k]);
    ++compared;
  }
  return {worst, compared};
}

BOOST_AUTO_TEST_CASE(adaptive_steps_give_the_fixed_step_curve_in_fewer_steps) {
  const CreepRun fixed({{"dt", num(10.0)}, {"step_tolerance", num(0.0)}});
  const CreepRun adaptive({});
  const auto [worst, compared] = worst_strain_difference(fixed, adaptive);
  const double steps_fixed = result(fixed.host, "quasi_static_steps");
  const double steps_adaptive = result(adaptive.host, "quasi_static_steps");
  BOOST_TEST_MESSAGE("adaptive: " << steps_adaptive << " steps against " << steps_fixed << " fixed; worst strain "
                                  << "difference " << worst << " over " << compared << " samples");
  BOOST_TEST(compared >= 150u);
  BOOST_TEST(worst < 0.01);
  BOOST_TEST(steps_adaptive < 0.5 * steps_fixed);
  BOOST_TEST(result(adaptive.host, "timestep_adaptive") == 1.0);
  BOOST_TEST(result(fixed.host, "timestep_adaptive") == 0.0);
  BOOST_TEST(result(adaptive.host, "servo_max_rel_deviation_hold") < 0.02);
}

// The solver of large specimens (conjugate gradients preconditioned by hypre's algebraic multigrid, main solves
// to a relative residual of 1e-3 instead of a factorisation's 1e-9), forced on the block: the factorised run's
// curve within 0.5% of strain at every sample, with no factorisation (measured 2.2e-6 on 2026-12-23).
BOOST_AUTO_TEST_CASE(multigrid_solver_gives_the_factorised_curve) {
  if (!creepdem::multigrid_available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to compare");
    return;
  }
  const CreepRun& multigrid = multigrid_run();
  const auto [worst, compared] = worst_strain_difference(quasi_static_run(), multigrid);
  BOOST_TEST_MESSAGE("multigrid: " << result(multigrid.host, "quasi_static_multigrid_setups") << " set-ups, "
                                   << result(multigrid.host, "quasi_static_cg_iterations_total")
                                   << " iterations in all; worst strain difference " << worst << " over "
                                   << compared << " samples");
  BOOST_TEST(compared >= 150u);
  BOOST_TEST(worst < 0.005);
  BOOST_TEST(result(multigrid.host, "quasi_static_factorisations") == 0.0);
  BOOST_TEST(result(multigrid.host, "quasi_static_multigrid_setups") >= 1.0);
  BOOST_TEST(result(multigrid.host, "servo_max_rel_deviation_hold") < 0.02);
}

// Main solves set up a hierarchy of their own K (QuasiStaticOptions::multigrid_setup_every_main_solve, without
// refreshing): at least one set-up per load step, more than when a kept hierarchy is renewed only once it needs
// twice the iterations its rate of convergence predicts, and the same curve either way.
BOOST_AUTO_TEST_CASE(multigrid_main_solves_set_up_their_own_hierarchy) {
  if (!creepdem::multigrid_available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to compare");
    return;
  }
  const CreepRun& fresh = multigrid_run();
  const CreepRun kept({{"dt", num(10.0)}}, true, Hierarchy::kept);
  const double fresh_setups = result(fresh.host, "quasi_static_multigrid_setups");
  const double kept_setups = result(kept.host, "quasi_static_multigrid_setups");
  const auto [worst, compared] = worst_strain_difference(kept, fresh);
  BOOST_TEST_MESSAGE("set-ups: " << fresh_setups << " fresh, " << kept_setups << " kept; iterations "
                                 << result(fresh.host, "quasi_static_cg_iterations_total") << " and "
                                 << result(kept.host, "quasi_static_cg_iterations_total")
                                 << "; worst strain difference " << worst);
  // One main solve per step at least: (ramp + hold) / dt steps.
  BOOST_TEST(fresh_setups >= (kRamp + kHold) / 10.0);
  BOOST_TEST(kept_setups < 0.5 * fresh_setups);
  BOOST_TEST(result(fresh.host, "quasi_static_multigrid_refreshes") == 0.0);
  BOOST_TEST(result(kept.host, "quasi_static_multigrid_refreshes") == 0.0);
  BOOST_TEST(worst < 0.005);
}

// Hierarchies refreshed from each solve's K (QuasiStaticOptions::multigrid_refresh_main and
// multigrid_refresh_corrections): a refresh for nearly every solve instead of a set-up, and the curve of main
// solves with hierarchies set up from their own K.
BOOST_AUTO_TEST_CASE(multigrid_refreshed_hierarchies_give_the_set_up_curve) {
  if (!creepdem::multigrid_available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to compare");
    return;
  }
  const CreepRun refreshed({{"dt", num(10.0)}}, true, Hierarchy::refreshed);
  const CreepRun& set_up = multigrid_run();
  const double setups = result(refreshed.host, "quasi_static_multigrid_setups");
  const double refreshes = result(refreshed.host, "quasi_static_multigrid_refreshes");
  const auto [worst, compared] = worst_strain_difference(refreshed, set_up);
  BOOST_TEST_MESSAGE("refreshed: " << setups << " set-ups, " << refreshes << " refreshes, "
                                   << result(refreshed.host, "quasi_static_cg_iterations_total")
                                   << " iterations; set up: " << result(set_up.host, "quasi_static_multigrid_setups")
                                   << " set-ups, " << result(set_up.host, "quasi_static_cg_iterations_total")
                                   << " iterations; worst strain difference " << worst);
  BOOST_TEST(compared >= 150u);
  BOOST_TEST(worst < 0.005);
  BOOST_TEST(refreshes >= (kRamp + kHold) / 10.0 - setups);
  BOOST_TEST(setups < 0.5 * result(set_up.host, "quasi_static_multigrid_setups"));
}

// The multigrid's two smoothers (QuasiStaticOptions::multigrid_chebyshev): the same curve; Chebyshev polynomials
// take more iterations than Gauss-Seidel sweeps (each cheaper on a large K: bench/README.md).
BOOST_AUTO_TEST_CASE(multigrid_smoothers_give_the_same_curve) {
  if (!creepdem::multigrid_available()) {
    BOOST_TEST_MESSAGE("this build has no hypre: nothing to compare");
    return;
  }
  const CreepRun& chebyshev = multigrid_run();
  const CreepRun gauss_seidel({{"dt", num(10.0)}}, true, Hierarchy::set_up, false);
  const double its_chebyshev = result(chebyshev.host, "quasi_static_cg_iterations_total");
  const double its_gauss_seidel = result(gauss_seidel.host, "quasi_static_cg_iterations_total");
  const auto [worst, compared] = worst_strain_difference(gauss_seidel, chebyshev);
  BOOST_TEST_MESSAGE("iterations: " << its_chebyshev << " Chebyshev, " << its_gauss_seidel
                                    << " Gauss-Seidel; worst strain difference " << worst);
  BOOST_TEST(compared >= 150u);
  BOOST_TEST(worst < 0.005);
  BOOST_TEST(its_chebyshev > its_gauss_seidel);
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

// The explicit integrator with hold steps growing with time (dt_growth): its lowest period stays a fixed small
// fraction of the time since loading, so its curve follows the quasi-static one at every sample of the hold, not
// only at the end, with masses and steps that grow 100-fold over the hold.
BOOST_AUTO_TEST_CASE(dynamic_growing_steps_follow_the_quasi_static_curve_through_the_hold) {
  const CreepRun growing({{"integrator", txt("dynamic")}, {"dt_growth", num(3e-4)}, {"dt", num(5.0)}});
  const auto [worst, compared] = worst_strain_difference(quasi_static_run(), growing);
  BOOST_TEST_MESSAGE("growing steps: " << result(growing.host, "loading_steps") << " steps, largest "
                                       << result(growing.host, "timestep_hold_largest_s") << " s, KE/SE max "
                                       << result(growing.host, "kinetic_to_stored_energy_max") << "; " << compared
                                       << " quasi-static samples, worst relative difference " << worst);
  BOOST_TEST(compared > 50u);
  BOOST_TEST(worst < 0.01);
  // The step grew from the ramp's (10 s / ramp_steps) to 3e-4 x the 1510 s at the end of the hold.
  BOOST_TEST(result(growing.host, "timestep_hold_largest_s") == 3e-4 * (kRamp + kHold),
             boost::test_tools::tolerance(0.06));
  BOOST_TEST(result(growing.host, "inertia_warning") == 0.0);
  check_burgers_shape(growing);
}

// The guard is the platen force imbalance (the specimen's net inertial force), not kinetic / stored energy: hold
// steps growing ten times as fast (dt_growth 3e-3) leave the curve 1.8% off the quasi-static one with kinetic /
// stored energy still under 1e-3 (4.4e-4 measured: the old guard was silent), while the top and bottom platen
// forces differ by 6.4% of the load; the stage must warn. At 3e-4 (above) they differ by 3.8% and it does not.
BOOST_AUTO_TEST_CASE(inertia_guard_is_the_platen_imbalance_not_the_kinetic_energy) {
  const CreepRun growing({{"integrator", txt("dynamic")}, {"dt_growth", num(3e-3)}, {"dt", num(50.0)}});
  const auto [worst, compared] = worst_strain_difference(quasi_static_run(), growing);
  BOOST_TEST_MESSAGE("dt_growth 3e-3: worst relative difference "
                     << worst << " over " << compared << " samples, KE/SE max "
                     << result(growing.host, "kinetic_to_stored_energy_max") << ", platen imbalance max "
                     << result(growing.host, "platen_force_imbalance_max"));
  BOOST_TEST(worst > 0.01);
  BOOST_TEST(result(growing.host, "kinetic_to_stored_energy_max") < 1e-3);
  BOOST_TEST(result(growing.host, "platen_force_imbalance_max") > 0.05);
  BOOST_TEST(result(growing.host, "inertia_warning") == 1.0);
  BOOST_TEST(result(dynamic_run().host, "platen_force_imbalance_max") < 0.05);
}

BOOST_AUTO_TEST_CASE(recovery_after_unloading_follows_boltzmann_superposition) {
  const double hold = 900, recovery = 900, seating = 0.01 * kStress;
  const CreepRun r({{"duration", num(hold)}, {"recovery", num(recovery)}, {"dt", num(10.0)}});
  const double E1 = result(r.host, "burgers_fit_E1_pa"), E2 = result(r.host, "burgers_fit_E2_pa");
  const double eta1 = result(r.host, "burgers_fit_eta1_pa_s"), eta2 = result(r.host, "burgers_fit_eta2_pa_s");
  const std::vector<Ramp> history{{0, kRamp, kStress / kRamp},
                                  {kRamp + hold, 2 * kRamp + hold, (seating - kStress) / kRamp}};
  const auto& t = r.host.arrays.at("creep_time_s");
  const auto& e = r.host.arrays.at("creep_strain");
  const double peak = boltzmann_strain(E1, E2, eta1, eta2, history, kRamp + hold);
  double worst = 0;
  size_t compared = 0;
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] > 2 * kRamp + hold) {
      worst = std::max(worst, std::abs(e[k] - boltzmann_strain(E1, E2, eta1, eta2, history, t[k])) / peak);
      ++compared;
    }
  BOOST_TEST_MESSAGE("recovery: " << compared << " samples, worst |simulated - Boltzmann| / peak strain " << worst
                                  << ", recovered fraction " << result(r.host, "creep_recovered_fraction"));
  BOOST_TEST(compared > 50u);
  BOOST_TEST(worst < 0.01);
  // postprocess' recovered fraction is (strain at the end of the hold - final strain) / the former.
  size_t end_hold = 0;
  while (t[end_hold + 1] <= kRamp + hold + 1e-9) ++end_hold;
  BOOST_TEST(result(r.host, "creep_recovered_fraction") == (e[end_hold] - e.back()) / e[end_hold],
             boost::test_tools::tolerance(1e-9));
  BOOST_TEST(result(r.host, "creep_recovered_fraction") > 0.5);
}

// A seated start (release_time): the block stands under the seating stress (here 20% of the load) for 10 s
// before the ramp from there to the load, and the strain is measured from the seated height. By Boltzmann
// superposition of the Burger's body fitted to the unseated run, the seating strain (release_strain) is that of
// a seating step held 10 s, and seated strain + seating strain is the strain of the whole history at every
// sample of the hold. Not resetting the zero would put the curve about 20% off; not applying the seating stress would
// leave release_strain at zero. postprocess' fit of the seated run is the unseated run's.
BOOST_AUTO_TEST_CASE(a_seated_start_measures_the_strain_from_the_seated_height) {
  const double release = 10, seating = 0.2 * kStress;
  const CreepRun seated({{"dt", num(10.0)}, {"release_time", num(release)}, {"seating_fraction", num(0.2)}});
  const auto& fit = quasi_static_run().host;
  const double E1 = result(fit, "burgers_fit_E1_pa"), E2 = result(fit, "burgers_fit_E2_pa");
  const double eta1 = result(fit, "burgers_fit_eta1_pa_s"), eta2 = result(fit, "burgers_fit_eta2_pa_s");
  // Time from the start of the release; its first step (dt_ramp / 4 = 0.125 s) puts the seating stress on.
  const std::vector<Ramp> history{{0, 0.125, seating / 0.125},
                                  {release, release + kRamp, (kStress - seating) / kRamp}};
  const double seating_strain = boltzmann_strain(E1, E2, eta1, eta2, history, release);
  const auto& t = seated.host.arrays.at("creep_time_s");
  const auto& e = seated.host.arrays.at("creep_strain");
  const auto& s = seated.host.arrays.at("creep_stress_pa");
  BOOST_TEST(t.front() == 0.0);
  BOOST_TEST(e.front() == 0.0);
  BOOST_TEST(s.front() == seating, boost::test_tools::tolerance(0.02));
  BOOST_TEST(result(seated.host, "release_strain") == seating_strain, boost::test_tools::tolerance(0.03));
  double worst = 0;
  size_t compared = 0;
  for (size_t k = 0; k < t.size(); ++k)
    if (t[k] > kRamp + 1e-9) {
      const double whole = boltzmann_strain(E1, E2, eta1, eta2, history, release + t[k]);
      worst = std::max(worst, std::abs(e[k] + result(seated.host, "release_strain") - whole) / whole);
      ++compared;
    }
  BOOST_TEST_MESSAGE("seated start: release strain " << result(seated.host, "release_strain") << " (Boltzmann "
                                                     << seating_strain << "), " << compared
                                                     << " hold samples, worst relative difference " << worst);
  BOOST_TEST(compared >= 150u);
  BOOST_TEST(worst < 0.01);
  BOOST_TEST(result(seated.host, "servo_max_rel_deviation_hold") < 0.02);
  // postprocess fits the whole strain (the seating's added back): the unseated run's Burger's body. Fitting the
  // zeroed curve instead would make E1 a quarter stiffer.
  for (const char* key : {"burgers_fit_E1_pa", "burgers_fit_E2_pa", "burgers_fit_eta1_pa_s", "burgers_fit_eta2_pa_s"})
    BOOST_TEST(result(seated.host, key) == result(fit, key), boost::test_tools::tolerance(0.02));
}

BOOST_AUTO_TEST_CASE(inertia_guard_warns_when_steps_are_coarse_for_a_tall_block) {
  // 5 x 5 x 10 cells (1000 spheres, 20 layers): its lowest period at 2 s steps is several hundred seconds, so
  // the mass-scaled response lags the quasi-static one and the guard must say so.
  creepdem::StageHost host(test_stage::registry(), 7, 40.0, test_stage::out_dir("stage_loading"));
  test_block::fcc_block(host, 5, 5, 10);
  test_stage::run(host, "contact_assignment");
  test_stage::run(
      host, "loading",
      {{"integrator", txt("dynamic")}, {"dt", num(2.0)}, {"ramp_steps", num(500)}, {"duration", num(600.0)}});
  BOOST_TEST_MESSAGE("tall block, 2 s steps: KE/SE max " << result(host, "kinetic_to_stored_energy_max")
                                                         << ", platen imbalance max "
                                                         << result(host, "platen_force_imbalance_max"));
  BOOST_TEST(result(host, "kinetic_to_stored_energy_max") > 1e-3);
  BOOST_TEST(result(host, "inertia_warning") == 1.0);
  bool logged = false;
  for (const auto& line : host.log_lines) logged = logged || line.find("platen forces differed") != std::string::npos;
  BOOST_TEST(logged);
}

// A servo that cannot hold its target is a fault: the dynamic integrator's platen servo with its speed capped
// at 1e-9 of the specimen's height per step (servo_max_strain_step, 1e-4 by default) cannot follow the specimen,
// and the platen stress falls far below its target; the stage must stop with when and why, not write a curve.
BOOST_AUTO_TEST_CASE(a_servo_that_cannot_hold_its_target_stops_the_run) {
  creepdem::StageHost host(test_stage::registry(), 7, 40.0, test_stage::out_dir("stage_loading_servo_fault"));
  test_block::fcc_block(host, 8, 8, 3);
  test_stage::run(host, "contact_assignment", {{"wall_model", txt("linear")}});
  const creepdem::ParamMap bad{{"stress", num(kStress)},           {"ramp_time", num(kRamp)},
                               {"duration", num(kHold)},           {"integrator", txt("dynamic")},
                               {"platen_control", txt("servo")},   {"dt", num(0.25)},
                               {"servo_max_strain_step", num(1e-9)}};
  std::string message;
  try {
    test_stage::run(host, "loading", bad);
  } catch (const std::exception& e) {
    message = e.what();
  }
  BOOST_TEST_MESSAGE("servo fault: " << message);
  BOOST_TEST(message.find("cannot hold the target stress") != std::string::npos);
  BOOST_TEST(message.find("at t =") != std::string::npos);  // when
  BOOST_TEST(host.curves.size() < 200u);                     // it stopped, not ran the 1500 s hold through
  // and left the state to inspect
  bool snapshot = false;
  for (const auto& f : std::filesystem::directory_iterator(test_stage::out_dir("stage_loading_servo_fault")))
    snapshot |= f.path().filename().string().rfind("snapshot_servo_fault_step", 0) == 0;
  BOOST_TEST(snapshot);
}

