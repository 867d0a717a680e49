// pipelines/creep_validation.yaml at quick fidelity, end to end through the real CLI: the specimen is built,
// loaded at 0.6 MPa for 3 h (quasi-static), post-processed and reported. Checks what the study promises:
// a creep curve that rises and decelerates, both creep rates, a Burger's fit, and the report page.
#define BOOST_TEST_MODULE study_creep_validation
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::slurp;
}  // namespace

BOOST_AUTO_TEST_CASE(quick_fidelity_runs_end_to_end) {
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "creep_validation_quick";
  fs::remove_all(out);
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR
                          "/bin/creepdem run pipelines/creep_validation.yaml --fidelity quick --quiet --no-snapshots "
                          "--out " + out.string() + " > " + (out.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  BOOST_REQUIRE_MESSAGE(rc == 0, "creep_validation failed; see " << out.string() << ".log:\n" << slurp(out.string() + ".log"));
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
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "creep_validation_quick_dynamic";
  fs::remove_all(out);
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR
                          "/bin/creepdem run pipelines/creep_validation.yaml --fidelity quick --quiet --no-snapshots "
                          "--no-report --set stages.loading.integrator=dynamic --set stages.loading.duration=600s "
                          "--out " + out.string() + " > " + (out.string() + ".log") + " 2>&1";
  const int rc = std::system(cmd.c_str());
  BOOST_REQUIRE_MESSAGE(rc == 0, "dynamic creep_validation failed; see " << out.string() << ".log:\n"
                                     << slurp(out.string() + ".log"));
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary.contains("results") ? summary["results"] : summary;
  BOOST_TEST(double(r.at("kinetic_energy_at_start_j")) > 0);  // the preparation did leave motion
  BOOST_TEST(double(r.at("kinetic_energy_left_in_clumps_j")) == 0.0);
  BOOST_TEST(double(r.at("kinetic_to_stored_energy_max")) > 0);
  BOOST_TEST(double(r.at("creep_strain_end_of_hold")) > 1e-5);
  BOOST_TEST(double(r.at("creep_strain_end_of_hold")) < 0.05);
}
