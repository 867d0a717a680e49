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
// Each case first makes its measured curves afresh with the build under test (scripts/make_discrepancy_dataset.sh:
// the same specimen, seed and noise as the committed dataset) and runs a copy of the pipeline that reads them, so
// that the only difference between the DEM and the "measurement" is the effect planted. The committed curves were
// made by the build of their day; a later build that packs the specimen otherwise at round-off (another
// realisation: a few percent in the curve's shape) left, on the committed curves, a difference that the diagnosis
// rightly named as something else (retardation_spectrum instead of micro_macro_scaling, measured;
// datasets/README.md).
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

// Replaces the one occurrence of `from` in `text` by `to` (the test fails if it is not there once).
void replace_once(std::string& text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  BOOST_REQUIRE_MESSAGE(at != std::string::npos && text.find(from, at + 1) == std::string::npos,
                        "expected '" << from << "' once in the pipeline");
  text.replace(at, from.size(), to);
}

// The measured curves of `effect` (make_discrepancy_dataset.sh's EFFECT) made by this build into test_scratch,
// and a copy of pipelines/<pipeline> that reads them (its base pipeline by absolute path): the copy's path.
fs::path with_fresh_curves(const std::string& pipeline, const std::string& effect, const std::string& dataset,
                           const std::string& name) {
  const fs::path scratch = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch";
  fs::create_directories(scratch);
  const fs::path curves = scratch / (name + "_measured.csv"), log = scratch / (name + "_measured.log");
  fs::remove(curves);
  const std::string make = "cd " CREEPDEM_SOURCE_DIR " && EFFECT=" + effect + " TARGET=" + curves.string() +
                           " CREEPDEM=" CREEPDEM_BINARY_DIR "/bin/creepdem bash scripts/make_discrepancy_dataset.sh" +
                           " > " + log.string() + " 2>&1";
  BOOST_REQUIRE_MESSAGE(std::system(make.c_str()) == 0, "making " << curves << " failed:\n" << slurp(log));
  std::string text = slurp(fs::path(CREEPDEM_SOURCE_DIR) / "pipelines" / pipeline);
  replace_once(text, "measured: ../datasets/" + dataset, "measured: " + curves.string());
  replace_once(text, "base: creep_validation.yaml", "base: " CREEPDEM_SOURCE_DIR "/pipelines/creep_validation.yaml");
  const fs::path copy = scratch / (name + ".yaml");
  std::ofstream(copy) << text;
  return copy;
}

// Runs `pipeline` into test_scratch/<name> through the CLI, from the source tree; its summary results.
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
  const fs::path pipeline =
      with_fresh_curves("discrepancy.yaml", "scaling", "discrepancy_measured.csv", "discrepancy_loop");
  const auto r = run_loop(pipeline.string(), "discrepancy_loop", out);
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
  const fs::path pipeline =
      with_fresh_curves("discrepancy_stress.yaml", "stress", "discrepancy_stress_measured.csv", "discrepancy_stress");
  const auto r = run_loop(pipeline.string(), "discrepancy_stress", out);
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
  const fs::path pipeline =
      with_fresh_curves("discrepancy_damage.yaml", "damage", "discrepancy_damage_measured.csv", "discrepancy_damage");
  const auto r = run_loop(pipeline.string(), "discrepancy_damage", out);
  BOOST_TEST(r["discrepancy_cause"].get<std::string>() == "tertiary_damage");
  BOOST_TEST(r["extension"].get<std::string>() == "burgers_damage");
  const double rate = r["damage_rate_per_s"].get<double>();
  BOOST_TEST(rate > 4.5e-5);
  BOOST_TEST(rate < 7.5e-5);
  BOOST_TEST(r["gain_heldout"].get<double>() > 0.5);
  BOOST_TEST(slurp(out / "extended.yaml").find("burgers_damage") != std::string::npos);
}
