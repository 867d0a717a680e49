// The burgers_fit stage: Levenberg-Marquardt fit of the Burger's compliance to curve files.
#define BOOST_TEST_MODULE burgers_fit
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <string>

#include "test_stage_run_helpers.hpp"

namespace fs = std::filesystem;
using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

const fs::path kData = fs::path(CREEPDEM_SOURCE_DIR) / "datasets";

std::string run_error(creepdem::StageHost& host, const creepdem::ParamMap& params) {
  try {
    test_stage::run(host, "burgers_fit", params);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

fs::path write_file(const fs::path& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir / name) << text;
  return dir / name;
}

// J(t) of a Burger's body, 1/MPa.
double burgers_J(double t, double E1, double E2, double eta1, double eta2) {
  return 1 / E1 + t / eta1 + (1 - std::exp(-E2 * t / eta2)) / E2;
}

}  // namespace

// The reconstructed bending curves (datasets/, made from Table 2 with 0.5 % noise) give Table 2 back.
BOOST_AUTO_TEST_CASE(recovers_table2_from_reconstructed_curves) {
  const auto out = test_stage::out_dir("burgers_fit_table2");
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  test_stage::run(host, "burgers_fit",
                  {{"curves", txt((kData / "bending_creep_reconstructed.csv").string())},
                   {"reference", txt((kData / "table2_burgers.csv").string())}});
  struct Row {
    const char* tag;
    double E1, E2, eta1, eta2;
  };
  // Table 2 of the paper (MPa, MPa*s).
  const Row table2[] = {{"25C", 1761.43, 1315.283, 4.03e6, 5.61e5},
                        {"40C", 1105.924, 705.477, 2.52e6, 4.57e5},
                        {"60C", 745.94, 480.807, 1.94e6, 3.24e5}};
  for (const auto& r : table2) {
    const std::string k = std::string("fit_") + r.tag + "_";
    BOOST_TEST_CONTEXT(r.tag) {
      BOOST_TEST(result(host, k + "E1_mpa") == r.E1, boost::test_tools::tolerance(0.05));
      BOOST_TEST(result(host, k + "E2_mpa") == r.E2, boost::test_tools::tolerance(0.05));
      BOOST_TEST(result(host, k + "eta1_mpa_s") == r.eta1, boost::test_tools::tolerance(0.05));
      BOOST_TEST(result(host, k + "eta2_mpa_s") == r.eta2, boost::test_tools::tolerance(0.05));
      BOOST_TEST(result(host, k + "r2") > 0.99);
      // The stage's own difference to the reference file agrees with ours.
      BOOST_TEST(result(host, k + "E1_rel_diff") == result(host, k + "E1_mpa") / r.E1 - 1,
                 boost::test_tools::tolerance(1e-9));
    }
  }
  BOOST_TEST(result(host, "fit_curve_count") == 3.0);

  // The CSV in the run folder: a header and one line per curve; the curves: data_ and fit_ for each.
  std::ifstream csv(out / "burgers_fit.csv");
  BOOST_REQUIRE(csv.good());
  int lines = 0;
  for (std::string l; std::getline(csv, l);) ++lines;
  BOOST_TEST(lines == 4);
  int data = 0, fit = 0;
  for (const auto& row : host.curves) {
    data += row.curve == "data_reconstructed_bending_40C";
    fit += row.curve == "fit_reconstructed_bending_40C";
  }
  BOOST_TEST(data == 181);
  BOOST_TEST(fit == 181);
}

// Noise-free data from parameters unlike Table 2 (and a stress other than 1 MPa, so strain/stress matters):
// the fit must find them to high precision. Also checks `select` and `base_dir`.
BOOST_AUTO_TEST_CASE(exact_on_noise_free_curve) {
  const auto out = test_stage::out_dir("burgers_fit_exact");
  const double E1 = 500, E2 = 300, eta1 = 1.2e6, eta2 = 1.0e5, sigma = 0.25;
  std::string text = "curve,time_s,stress_mpa,temperature_c,strain\n";
  for (int k = 0; k <= 240; ++k) {
    const double t = 30.0 * k;
    text += "synthetic," + std::to_string(t) + "," + std::to_string(sigma) + ",33," +
            std::to_string(sigma * burgers_J(t, E1, E2, eta1, eta2) * 1e6) + "e-6\n";
    text += "other," + std::to_string(t) + ",0.1,20," + std::to_string(1e-4 * (1 + t / 1e4)) + "\n";
  }
  write_file(out, "synthetic.csv", text);
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  test_stage::run(host, "burgers_fit",
                  {{"curves", txt("synthetic.csv")}, {"base_dir", txt(out.string())}, {"select", txt("synthetic")},
                   {"reference", txt("")}});
  BOOST_TEST(result(host, "fit_curve_count") == 1.0);
  BOOST_TEST(result(host, "fit_33C_E1_mpa") == E1, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(result(host, "fit_33C_E2_mpa") == E2, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(result(host, "fit_33C_eta1_mpa_s") == eta1, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(result(host, "fit_33C_eta2_mpa_s") == eta2, boost::test_tools::tolerance(1e-4));
  BOOST_TEST(result(host, "fit_33C_r2") > 0.999999);
}

// Bad input is rejected with the file and the line.
BOOST_AUTO_TEST_CASE(bad_rows_name_file_and_line) {
  const auto out = test_stage::out_dir("burgers_fit_bad");
  const std::string head = "curve,time_s,stress_mpa,temperature_c,strain\n";
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);

  const auto text_in_number = write_file(out, "bad_number.csv", head + "a,0,0.1,40,1e-4\na,abc,0.1,40,2e-4\n");
  std::string e = run_error(host, {{"curves", txt(text_in_number.string())}, {"reference", txt("")}});
  BOOST_TEST(e.find("bad_number.csv:3") != std::string::npos, e);
  BOOST_TEST(e.find("time_s") != std::string::npos, e);

  const auto short_row = write_file(out, "short_row.csv", head + "a,0,0.1,40,1e-4\na,60,0.1,40,2e-4\na,120,0.1\n");
  e = run_error(host, {{"curves", txt(short_row.string())}, {"reference", txt("")}});
  BOOST_TEST(e.find("short_row.csv:4") != std::string::npos, e);

  const auto backwards = write_file(out, "backwards.csv", head + "a,0,0.1,40,1e-4\na,60,0.1,40,2e-4\na,30,0.1,40,3e-4\n");
  e = run_error(host, {{"curves", txt(backwards.string())}, {"reference", txt("")}});
  BOOST_TEST(e.find("backwards.csv:4") != std::string::npos, e);

  e = run_error(host, {{"curves", txt((out / "does_not_exist.csv").string())}, {"reference", txt("")}});
  BOOST_TEST(e.find("does_not_exist.csv") != std::string::npos, e);
}
