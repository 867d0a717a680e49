// Regression: a creep test with unloading and recovery on the quick specimen, at the conditions where the
// quasi-static solver once threw the loaded platen 28.6 m through the specimen at the end of the unloading ramp
// (0.80008 MPa, 66.665 s ramps, 1% seating stress; before loaded walls had a step cap): the run must finish,
// the platen must hold the seating stress through the recovery, and the strain must stay between zero and its
// value at the end of the hold (a viscoelastic body recovers part of its strain, never more than all of it).
#define BOOST_TEST_MODULE recovery_unloading
#include <boost/test/unit_test.hpp>
#include <creepdem/curves.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;
using test_files::slurp;

BOOST_AUTO_TEST_CASE(unloading_to_the_seating_stress_and_recovery_stay_physical) {
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "recovery_unloading";
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR
                          "/bin/creepdem run pipelines/creep_validation.yaml --fidelity quick --threads 1 --quiet "
                          "--no-report --no-snapshots --set 'stages.loading.stress=0.80008 MPa' "
                          "--set 'stages.loading.ramp_time=66.665 s' --set 'stages.loading.duration=10733.335 s' "
                          "--set 'stages.loading.recovery=3610 s' --out " +
                          out.string() + " > " + log + " 2>&1";
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "the run failed; see " << log << ":\n" << slurp(log));
  const auto curves = creepdem::read_curves(out / "curves.csv");
  BOOST_REQUIRE_EQUAL(curves.size(), 1u);
  const auto& c = curves.front();
  double hold_end = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.time_s[i] <= 10800.0 + 1e-6) hold_end = c.strain[i];
  BOOST_TEST_REQUIRE(hold_end > 0);
  size_t recovery_rows = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.time_s[i] < 10800.0 + 66.665 + 1e-6) continue;  // the unloading ramp
    ++recovery_rows;
    BOOST_TEST_CONTEXT("t = " << c.time_s[i] << " s") {
      BOOST_TEST(c.stress_mpa[i] == 0.0080008, boost::test_tools::tolerance(0.02));
      BOOST_TEST(c.strain[i] > 0.0);
      BOOST_TEST(c.strain[i] < hold_end);
    }
  }
  BOOST_TEST(recovery_rows > 10u);
  BOOST_TEST_MESSAGE("strain at the end of the hold " << hold_end << ", at the end of recovery " << c.strain.back());
}
