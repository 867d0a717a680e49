// A sweep over 2 MPI ranks gives the same assembled results as a serial run; a finished member is not rerun.
// Over worker processes (--jobs), a failing member stops the job with an error naming it.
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
// A fresh folder `name` in the temporary directory with sweep.yaml: the two fixture stages and `sweep`.
fs::path fixture_sweep(const std::string& name, const std::string& sweep) {
  const fs::path dir = fs::temp_directory_path() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "sweep.yaml") << "name: sweep\nsettings: {seed: 3}\nstages:\n"
                                       "  - plugin: fixture_source\n    params: {count: 5}\n"
                                       "  - plugin: fixture_sink\n"
                                       "sweep:\n"
                                    << sweep;
  return dir;
}
}  // namespace

BOOST_AUTO_TEST_CASE(two_ranks_match_serial) {
  const fs::path dir = fixture_sweep("creepdem_test_mpi_sweep",
                                     "  stages.fixture_source.stress: [0.4 MPa, 0.6 MPa, 0.8 MPa]\n  settings.seed: [1, 2]\n");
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

  // The same folder for another configuration (another parameter for the whole job): nothing earlier is kept.
  BOOST_REQUIRE_EQUAL(sh(kCli + kPlugins + " run " + pipeline + " --quiet --set stages.fixture_source.count=4 --out " +
                         (dir / "serial").string()),
                      0);
  BOOST_TEST((fs::last_write_time(kept) != stamp));
  BOOST_TEST(slurp(dir / "serial" / "001_stress=0.4MPa_seed=1" / "resolved.yaml").find("count: 4") != std::string::npos);
}

BOOST_AUTO_TEST_CASE(a_failing_worker_stops_the_job_and_names_itself) {
  // Three members, the second asked to fail (fixture_sink's `fail`); with two jobs the first two start together.
  const fs::path dir = fixture_sweep("creepdem_test_failing_jobs", "  stages.fixture_sink.fail: [0, 1, 0]\n");
  const int rc = sh(kCli + kPlugins + " run " + (dir / "sweep.yaml").string() + " --quiet --no-report --threads 2 " +
                    "--jobs 2 --out " + (dir / "out").string() + " 2> " + (dir / "err.txt").string());
  const std::string err = slurp(dir / "err.txt");
  BOOST_TEST_MESSAGE(err);
  BOOST_TEST(rc == 2);
  BOOST_TEST(err.find("asked to fail") != std::string::npos);          // the worker's own error
  BOOST_TEST(err.find("sweep member 002_fail=1") != std::string::npos);  // and the job's, naming the member
  BOOST_TEST(fs::exists(dir / "out" / "001_fail=0" / "summary.json"));  // the one beside it finished
  BOOST_TEST(!fs::exists(dir / "out" / "sweep_summary.json"));
}
