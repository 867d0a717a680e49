// pipelines/discrepancy.yaml end to end at quick fidelity, through the real CLI: the base DEM against the
// synthetic measured curves (datasets/discrepancy_measured.csv: the base specimen's own response with its
// compliance x 1.6, plus noise; scripts/make_discrepancy_dataset.sh), the diagnosis, the conversion
// calibrated by DEM runs on the 0.4 and 0.8 MPa curves only, and the held-out 0.6 MPa curve. The loop is not
// told the factor: it must name micro_macro_scaling, find a conversion factor near 1/1.6 and cut the held-out
// error of the DEM. Also: the calibrated pipeline it writes validates, and the report draws its figures.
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
}  // namespace

BOOST_AUTO_TEST_CASE(the_loop_names_the_scaling_calibrates_it_on_the_dem_and_gains_on_the_held_out_curve) {
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "discrepancy_loop";
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const std::string cli = CREEPDEM_BINARY_DIR "/bin/creepdem";
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " + cli +
                          " run pipelines/discrepancy.yaml --fidelity quick --threads 1 --quiet --out " + out.string() +
                          " > " + log + " 2>&1";
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "discrepancy.yaml failed; see " << log << ":\n" << slurp(log));

  const auto summary = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& r = summary["results"];
  BOOST_TEST_MESSAGE("cause " << r["discrepancy_cause"] << ", factor " << r["conversion_factor"] << ", held-out RMSE base "
                              << r["base_rmse_heldout"] << " extended " << r["extended_rmse_heldout"] << ", gain "
                              << r["gain_heldout"] << " (macro " << r["macro_gain_heldout"] << "), " << r["dem_runs"]
                              << " DEM runs");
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
