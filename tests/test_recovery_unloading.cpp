// Regression: a creep test with unloading and recovery on the quick specimen, at the conditions where the
// quasi-static solver once threw the loaded platen 28.6 m through the specimen at the end of the unloading ramp
// (0.80008 MPa, 66.665 s ramps, 1% seating stress; before loaded walls had a step cap): the run must finish,
// the platen must hold the seating stress through the recovery, and the strain must stay between zero and its
// value at the end of the hold (a viscoelastic body recovers part of its strain, never more than all of it),
// falling smoothly. Also from 0.6 MPa, where the first recovery step once jumped.
#define BOOST_TEST_MODULE recovery_unloading
#include <boost/test/unit_test.hpp>
#include <creepdem/curves.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;
using test_files::slurp;

namespace {
// Loads the quick specimen to `stress` (MPa) over 66.665 s, holds to 3 h, unloads to the 1% seating stress over
// 66.665 s and follows 3610 s of recovery; checks the recovery rows.
void recovery_stays_physical(const std::string& stress, double seating_mpa, const std::string& name) {
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / name;
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR
                          "/bin/creepdem run pipelines/creep_validation.yaml --fidelity quick --threads 1 --quiet "
                          "--no-report --no-snapshots --set 'stages.loading.stress=" + stress + " MPa' "
                          "--set 'stages.loading.ramp_time=66.665 s' --set 'stages.loading.duration=10733.335 s' "
                          "--set 'stages.loading.recovery=3610 s' --out " +
                          out.string() + " > " + log + " 2>&1";
  BOOST_REQUIRE_MESSAGE(std::system(cmd.c_str()) == 0, "the run failed; see " << log << ":\n" << slurp(log));
  const auto curves = creepdem::read_curves(out / "curves.csv");
  BOOST_REQUIRE_EQUAL(curves.size(), 1u);
  const auto& c = curves.front();
  double hold_end = 0, unloaded = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.time_s[i] <= 10800.0 + 1e-6) hold_end = c.strain[i];
    if (c.time_s[i] <= 10800.0 + 66.665 + 1e-6) unloaded = c.strain[i];  // end of the unloading ramp
  }
  BOOST_TEST_REQUIRE(hold_end > 0);
  size_t recovery_rows = 0;
  double previous = unloaded;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.time_s[i] < 10800.0 + 66.665 + 1e-6) continue;  // the unloading ramp
    ++recovery_rows;
    BOOST_TEST_CONTEXT("t = " << c.time_s[i] << " s") {
      BOOST_TEST(c.stress_mpa[i] == seating_mpa, boost::test_tools::tolerance(0.02));
      BOOST_TEST(c.strain[i] > 0.0);
      BOOST_TEST(c.strain[i] < hold_end);
      // Under a constant seating load a viscoelastic body only recovers: no jump, no rise (the seating load's
      // own creep is 1% of the hold's), and no sample more than 5% of the hold strain below the one before (the
      // Kelvin recovery takes up to 2% a sample here; the old jump took 130%).
      BOOST_TEST(c.strain[i] <= previous + 1e-3 * hold_end);
      BOOST_TEST(c.strain[i] >= previous - 5e-2 * hold_end);
    }
    previous = c.strain[i];
  }
  BOOST_TEST(recovery_rows > 10u);
  BOOST_TEST_MESSAGE(name << ": strain at the end of the hold " << hold_end << ", unloaded " << unloaded
                          << ", at the end of recovery " << c.strain.back());
}
}  // namespace

// Where the platen was once thrown through the specimen.
BOOST_AUTO_TEST_CASE(unloading_from_0_8_mpa_and_recovery_stay_physical) {
  recovery_stays_physical("0.80008", 0.0080008, "recovery_unloading");
}

// Where the first recovery step once released 29 contacts, left a body 363 N out of balance and lifted the
// platen 25 micrometres (strain -2.7e-4), before rotations were tied by a fraction of their own stiffness.
BOOST_AUTO_TEST_CASE(unloading_from_0_6_mpa_and_recovery_stay_physical) {
  recovery_stays_physical("0.6", 0.006, "recovery_unloading_06");
}
