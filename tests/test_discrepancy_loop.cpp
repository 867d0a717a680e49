// pipelines/discrepancy.yaml end to end at quick fidelity, through the real CLI: the base DEM against the
// synthetic measured curves (datasets/discrepancy_measured.csv: the base specimen's own response with its
// compliance x 1.6, plus noise; scripts/make_discrepancy_dataset.sh), the diagnosis, the conversion
// calibrated by DEM runs on the 0.4 and 0.8 MPa curves only, and the held-out 0.6 MPa curve. The loop is not
// told the factor: it must name micro_macro_scaling, find a conversion factor near 1/1.6 and cut the held-out
// error of the DEM. Also: the calibrated pipeline it writes validates, and the report draws its figures.
// Second case, pipelines/discrepancy_stress.yaml: curves made by the DEM with Norton dashpots of exponent 2
// (datasets/discrepancy_stress_measured.csv, no recovery): the loop must name stress_nonlinearity (not
// viscoplastic_flow, which needs a recovery to be seen), find the exponent by DEM runs on 0.4 and 0.8 MPa and
// predict 0.6 MPa better than the base DEM.
#define BOOST_TEST_MODULE discrepancy_loop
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

// Runs `pipeline` (relative to the source tree) into test_scratch/<name> through the CLI; its summary results.
nlohmann::json run_loop(const std::string& pipeline, const std::string& name, fs::path& out) {
  out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / name;
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR "/bin/creepdem run " + pipeline +
                          " --fidelity quick --threads 1 --quiet --out " + out.string() + " > " + log + " 2>&1";
  if (std::system(cmd.c_str()) != 0) BOOST_FAIL(pipeline << " failed; see " << log << ":\n" << slurp(log));
  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary["results"];
  BOOST_TEST_MESSAGE(pipeline << ": cause " << r["discrepancy_cause"] << ", held-out RMSE base " << r["base_rmse_heldout"]
                              << " extended " << r.value("extended_rmse_heldout", -1.0) << ", gain "
                              << r.value("gain_heldout", -1.0) << " (macro " << r["macro_gain_heldout"] << "), "
                              << r["dem_runs"] << " DEM runs");
  return r;
}
}  // namespace

BOOST_AUTO_TEST_CASE(the_loop_names_the_scaling_calibrates_it_on_the_dem_and_gains_on_the_held_out_curve) {
  fs::path out;
  const auto r = run_loop("pipelines/discrepancy.yaml", "discrepancy_loop", out);
  const std::string log = out.string() + ".log";
  const std::string cli = CREEPDEM_BINARY_DIR "/bin/creepdem";
  BOOST_TEST(r["discrepancy_cause"].get<std::string>() == "micro_macro_scaling");
  BOOST_TEST(r["extension"].get<std::string>() == "conversion_calibration");
  BOOST_TEST(r["curves_calibration"].get<double>() == 2.0);
  BOOST_TEST(r["curves_heldout"].get<double>() == 1.0);
  // Compliance x 1.6 hidden; the DEM is not exactly linear in its contact stiffness (the aggregate's linear
  // contacts and the platens are not scaled), so the factor is near 1/1.6, not at it.
  const double factor = r["conversion_factor"].get<double>();
  BOOST_TEST(factor > 0.5);
  BOOST_TEST(factor < 0.7);
  BOOST_TEST(r["gain_heldout"].get<double>() > 0.5);
  BOOST_TEST(r["extended_rmse_heldout"].get<double>() < r["base_rmse_heldout"].get<double>());

  // The diagnosis of the base run, and the calibrated pipeline (which validates and holds the factor).
  const auto diagnosis = nlohmann::json::parse(slurp(out / "diagnosis" / "diagnosis.json"));
  BOOST_TEST(diagnosis["cause"].get<std::string>() == "micro_macro_scaling");
  const std::string extended = slurp(out / "extended.yaml");
  BOOST_TEST(extended.find("conversion_calibration") != std::string::npos);
  BOOST_TEST(extended.find("fidelity: quick") != std::string::npos);  // the factor belongs to the quick specimen
  const std::string validate = "cd " CREEPDEM_SOURCE_DIR " && " + cli + " validate " + (out / "extended.yaml").string() +
                               " > " + log + ".validate 2>&1";
  BOOST_TEST(std::system(validate.c_str()) == 0, slurp(log + ".validate"));

  // curves.csv: each measured curve with its base and extended DEM prediction; the report draws them.
  const std::string curves = slurp(out / "curves.csv");
  for (const char* c : {"c06_measured", "c06_base", "c06_extended", "c04_extended", "c08_base"})
    BOOST_TEST(curves.find(std::string("\n") + c + ",") != std::string::npos, c);
  const std::string page = slurp(out / "report" / "discrepancy.html");
  for (const char* fig : {"figures/discrepancy_heldout.png", "figures/discrepancy_calibration.png"}) {
    BOOST_TEST(page.find(fig) != std::string::npos, fig);
    BOOST_TEST(slurp(out / "report" / fig).rfind("\x89PNG", 0) == 0u, fig);
  }
}

BOOST_AUTO_TEST_CASE(the_loop_names_stress_nonlinearity_finds_the_exponent_on_the_dem_and_gains) {
  fs::path out;
  const auto r = run_loop("pipelines/discrepancy_stress.yaml", "discrepancy_stress", out);
  BOOST_TEST(r["discrepancy_cause"].get<std::string>() == "stress_nonlinearity");
  BOOST_TEST(r["extension"].get<std::string>() == "burgers_powerlaw");
  // Exponent 2 hidden; the first guess comes from the measured stress exponent (about 1.36 here).
  const double n = r["powerlaw_exponent"].get<double>();
  BOOST_TEST(n > 1.7);
  BOOST_TEST(n < 2.3);
  BOOST_TEST(r["gain_heldout"].get<double>() > 0.5);
  const std::string extended = slurp(out / "extended.yaml");
  BOOST_TEST(extended.find("burgers_powerlaw") != std::string::npos);
  const std::string curves = slurp(out / "curves.csv");
  for (const char* c : {"c06_measured", "c06_base", "c06_extended"})
    BOOST_TEST(curves.find(std::string("\n") + c + ",") != std::string::npos, c);
}

// Third case, pipelines/discrepancy_damage.yaml: curves made by the DEM with Kachanov damage (damage_rate 6e-5
// 1/s) in its mortar contacts: the loop must name tertiary_damage and find the rate by DEM runs (one overshoot
// ruptures the specimen, which the bracket must survive) and gain on 0.6 MPa.
BOOST_AUTO_TEST_CASE(the_loop_names_tertiary_damage_finds_the_rate_on_the_dem_and_gains) {
  fs::path out;
  const auto r = run_loop("pipelines/discrepancy_damage.yaml", "discrepancy_damage", out);
  BOOST_TEST(r["discrepancy_cause"].get<std::string>() == "tertiary_damage");
  BOOST_TEST(r["extension"].get<std::string>() == "burgers_damage");
  const double rate = r["damage_rate_per_s"].get<double>();
  BOOST_TEST(rate > 4.5e-5);
  BOOST_TEST(rate < 7.5e-5);
  BOOST_TEST(r["gain_heldout"].get<double>() > 0.5);
  BOOST_TEST(slurp(out / "extended.yaml").find("burgers_damage") != std::string::npos);
}
