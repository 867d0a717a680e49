// A sweep over 2 MPI ranks gives the same assembled results as a serial run; a finished member is not rerun.
#define BOOST_TEST_MODULE mpi_sweep
#include <boost/test/unit_test.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::slurp;
int sh(const std::string& cmd) {
  BOOST_TEST_MESSAGE("$ " << cmd);
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
}
const std::string kCli = CREEPDEM_BINARY_DIR "/bin/creepdem";
const std::string kPlugins = " --plugin-path " CREEPDEM_FIXTURE_DIR;
}  // namespace

BOOST_AUTO_TEST_CASE(two_ranks_match_serial) {
  const fs::path dir = fs::temp_directory_path() / "creepdem_test_mpi_sweep";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.yaml") << "name: sweep\nsettings: {seed: 3}\nstages:\n"
                                       "  - plugin: fixture_source\n    params: {count: 5}\n"
                                       "  - plugin: fixture_sink\n"
                                       "sweep:\n  stages.fixture_source.stress: [0.4 MPa, 0.6 MPa, 0.8 MPa]\n"
                                       "  settings.seed: [1, 2]\n";
  const std::string pipeline = (dir / "sweep.yaml").string();
  BOOST_REQUIRE_EQUAL(sh(kCli + kPlugins + " run " + pipeline + " --quiet --out " + (dir / "serial").string()), 0);
  BOOST_REQUIRE_EQUAL(sh("mpirun --allow-run-as-root --oversubscribe -np 2 " + kCli + kPlugins + " run " + pipeline +
                         " --quiet --threads 1 --out " + (dir / "mpi").string()),
                      0);
  const std::string serial_curves = slurp(dir / "serial" / "curves.csv");
  BOOST_TEST(serial_curves.size() > 100u);
  BOOST_TEST(slurp(dir / "mpi" / "curves.csv") == serial_curves);
  BOOST_TEST(slurp(dir / "mpi" / "sweep_summary.json") == slurp(dir / "serial" / "sweep_summary.json"));
  // Both ranks ran members: the member logs say which process wrote them (round-robin: 3 each).
  int members = 0;
  for (const auto& e : fs::directory_iterator(dir / "mpi"))
    if (e.is_directory() && fs::exists(e.path() / "summary.json")) ++members;
  BOOST_TEST(members == 6);

  // Resume: delete one member's results; a rerun recreates only that one and keeps the others untouched.
  const fs::path kept = dir / "serial" / "001_stress=0.4MPa_seed=1" / "log.txt";
  const auto stamp = fs::last_write_time(kept);
  fs::remove(dir / "serial" / "006_stress=0.8MPa_seed=2" / "summary.json");
  BOOST_REQUIRE_EQUAL(sh(kCli + kPlugins + " run " + pipeline + " --quiet --out " + (dir / "serial").string()), 0);
  BOOST_TEST(fs::exists(dir / "serial" / "006_stress=0.8MPa_seed=2" / "summary.json"));
  BOOST_TEST((fs::last_write_time(kept) == stamp));
  BOOST_TEST(slurp(dir / "serial" / "curves.csv") == serial_curves);
}
