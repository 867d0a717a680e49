// pipelines/creep_validation.yaml at quick fidelity, end to end through the real CLI: the specimen is built,
// loaded at 0.6 MPa for 3 h (quasi-static), post-processed and reported. Checks what the study promises:
// a creep curve that rises and decelerates, both creep rates, a Burger's fit, and the report page.
#define BOOST_TEST_MODULE study_creep_validation
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <creepdem/curves.hpp>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::slurp;

// Runs pipelines/creep_validation.yaml at quick fidelity through the real CLI with `flags` into
// test_scratch/<folder> (its console output in <folder>.log); fails the test case when the run fails.
fs::path run_quick(const std::string& folder, const std::string& flags) {
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / folder;
  fs::remove_all(out);
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR
                          "/bin/creepdem run pipelines/creep_validation.yaml --fidelity quick --quiet --no-snapshots " +
                          flags + " --out " + out.string() + " > " + (out.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  BOOST_REQUIRE_MESSAGE(rc == 0, "creep_validation (" << flags << ") failed; see " << out.string() << ".log:\n"
                                                       << slurp(out.string() + ".log"));
  return out;
}
}  // namespace

BOOST_AUTO_TEST_CASE(quick_fidelity_runs_end_to_end) {
  const fs::path out = run_quick("creep_validation_quick", "");
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary.contains("results") ? summary["results"] : summary;
  const double initial = r.at("creep_rate_initial_per_s"), isokinetic = r.at("creep_rate_isokinetic_per_s");
  const double strain = r.at("creep_strain_end_of_hold");
  BOOST_TEST(strain > 1e-5);                 // it crept
  BOOST_TEST(strain < 0.05);                 // and did not collapse
  BOOST_TEST(initial > 0);
  BOOST_TEST(isokinetic > 0);
  BOOST_TEST(initial > 2 * isokinetic);      // deceleration, then the isokinetic stage
  BOOST_TEST(double(r.at("burgers_fit_r2")) > 0.99);
  BOOST_TEST(double(r.at("coarse_count")) > 100);
  const std::string curves = slurp(out / "curves.csv");
  BOOST_TEST(curves.rfind("curve,time_s,stress_mpa,temperature_c,strain", 0) == 0u);
  // The hold reached 3 h: the time of the last row (after the ramp) is at least 10800 s.
  const std::string last = curves.substr(curves.rfind('\n', curves.size() - 2) + 1);
  const double t_last = std::stod(last.substr(last.find(',') + 1));
  BOOST_TEST(t_last >= 10800.0);
  const std::string report = slurp(out / "report" / "index.html");
  BOOST_TEST(report.find("creep rate") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(dynamic_integrator_starts_on_the_clumped_specimen) {
  // The explicit (mass-scaled) integrator on the same specimen, 10 min of hold: the preparation leaves clumps
  // moving (tens of m/s at quick fidelity), which the host's stop_clumps (ABI 1.1) now stops, so the stage
  // starts instead of refusing; its inertia guard reports the kinetic-to-stored energy ratio of the hold.
  const fs::path out = run_quick("creep_validation_quick_dynamic",
                                 "--no-report --set stages.loading.integrator=dynamic "
                                 "--set stages.loading.duration=600s");
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary.contains("results") ? summary["results"] : summary;
  BOOST_TEST(double(r.at("kinetic_energy_at_start_j")) > 0);  // the preparation did leave motion
  BOOST_TEST(double(r.at("kinetic_energy_left_in_clumps_j")) == 0.0);
  BOOST_TEST(double(r.at("kinetic_to_stored_energy_max")) > 0);
  BOOST_TEST(double(r.at("creep_strain_end_of_hold")) > 1e-5);
  BOOST_TEST(double(r.at("creep_strain_end_of_hold")) < 0.05);
}

namespace {
// The quick specimen of seed 1 as one build packed it, kept in tests/data (scripts/make_test_specimen.sh): the
// ramp checks below run on it, not on the packing of the build under test. How the unseated specimen springs back
// in the ramp's first second depends on its realisation (bench/README.md, "ramp_refine"), and a change to the
// force loop's arithmetic at round-off packs another realisation; on this one the ramp converges in the step.
const std::string kRampSpecimen = "--specimen " CREEPDEM_SOURCE_DIR "/tests/data/creep_validation_quick_seed1.h5 ";

// The quasi-static ramp of the kept quick specimen (30 s of hold, one thread) with `settings`: its curve.
creepdem::Curve quasi_static_ramp(const std::string& name, const std::string& settings) {
  const fs::path out = run_quick("creep_validation_ramp_" + name, kRampSpecimen +
                                 "--no-report --threads 1 --set stages.loading.duration=30s " + settings);
  return creepdem::find_curve(creepdem::read_curves(out / "curves.csv"), "simulated", "curves.csv");
}

// Largest relative difference of `other` from `ref` at ref's samples from t0 to the end of the 10 s ramp (both
// runs sample the ramp every 0.5 s).
double worst_in_ramp(const creepdem::Curve& ref, const creepdem::Curve& other, double t0) {
  double worst = 0;
  size_t compared = 0;
  for (size_t k = 0; k < ref.size(); ++k) {
    const double t = ref.time_s[k], e = ref.strain[k];
    if (t < t0 - 1e-9 || t > 10.0 + 1e-9) continue;
    for (size_t m = 0; m < other.size(); ++m)
      if (std::abs(other.time_s[m] - t) < 1e-9)
        worst = std::max(worst, std::abs(other.strain[m] - e) / std::abs(e)), ++compared;
  }
  BOOST_TEST(compared == 18u);  // 1.5, 2, ..., 10 s
  return worst;
}
}  // namespace

BOOST_AUTO_TEST_CASE(refined_first_ramp_step_gives_the_ramp_of_ten_times_finer_steps) {
  // The specimen holds its packing's contact forces, which the side walls carried until loading removes them: in
  // the ramp's first second it springs back, then the platen's contacts close. The quasi-static step assumes a
  // response linear over the step, so the default 20 ramp steps take the first one in pieces (ramp_refine 2:
  // 1/4, 1/4, 1/2 of it); without them the strain stays ~1e-6 off over the whole ramp (measured: +8.6% at 2 s,
  // +0.6% at 10 s against 200 steps).
  const auto fine = quasi_static_ramp("fine", "--set stages.loading.ramp_steps=200");
  // The reference must have an answer to give: on some realisations of the specimen the springback picks its
  // equilibrium by the step and no step count converges (bench/README.md, "ramp_refine"); there the check cannot
  // be made, and says so instead of blaming the default steps (on the kept specimen it converges: 200 steps
  // within 0.13% of 400).
  const auto finer = quasi_static_ramp("finer", "--set stages.loading.ramp_steps=400");
  const double reference_spread = worst_in_ramp(finer, fine, 1.5);
  BOOST_TEST_MESSAGE("ramp of 200 steps against 400 from 1.5 s: " << reference_spread);
  BOOST_REQUIRE_MESSAGE(reference_spread < 0.01,
                        "the ramp of 200 steps is " << reference_spread * 100
                                                    << "% off that of 400 from 1.5 s: this specimen's unseated ramp "
                                                       "has no converged answer to check the default steps against");
  const auto refined = quasi_static_ramp("default", "");
  const auto plain = quasi_static_ramp("plain", "--set stages.loading.ramp_refine=0");
  const double refined_worst = worst_in_ramp(fine, refined, 1.5), plain_worst = worst_in_ramp(fine, plain, 1.5);
  BOOST_TEST_MESSAGE("ramp against 200 steps from 1.5 s: default " << refined_worst << ", unrefined " << plain_worst);
  BOOST_TEST(refined_worst < 0.015);
  BOOST_TEST(plain_worst > 0.03);
}

BOOST_AUTO_TEST_CASE(a_halving_that_leaves_the_force_as_it_was_is_not_repeated) {
  // With the ramp's first step in 5 pieces (ramp_refine 4) the first, 0.03 s long, leaves 0.065 N out of balance
  // on its 0.27 N platen load after its corrections, and so does every half of it (measured down to 2^-6 of it):
  // a residual of the springback that no shorter step removes. The solver keeps such a half
  // (QuasiStaticOptions::futile_halving_ratio) instead of halving down to max_halvings: 1 halving here, 6 before.
  const fs::path out = run_quick("creep_validation_ramp_refine4", kRampSpecimen + "--no-report --threads 1 --set "
                                 "stages.loading.duration=30s --set stages.loading.ramp_refine=4");
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary.contains("results") ? summary["results"] : summary;
  const int halvings = r.at("quasi_static_halvings");
  BOOST_TEST_MESSAGE("ramp_refine 4: " << halvings << " halvings");
  BOOST_TEST(halvings < 6);
}
