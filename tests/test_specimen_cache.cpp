// Sweep members that share their preparation build the specimen once (RunOptions::specimen_cache): a small
// sweep over the loading stress is run with the cache and without it; curves.csv and every member's results
// must be identical, the later members must say that their preparation came from the cache (and not build
// it: their summaries mark those stages), and the cache folder must be gone when the sweep ends. A member
// whose preparation differs (another seed) must build its own. Run two at a time (--jobs 2, worker processes),
// the same sweep must give the same files, each seed's second member waiting for the first one's specimen.
#define BOOST_TEST_MODULE specimen_cache
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::results_without_timings;
using test_files::slurp;
using test_files::stages_from_cache;
const fs::path kDir = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "specimen_cache";

const std::string kPipeline = std::string("name: cache_small\nsettings: {seed: 5, temperature_c: 40}\n") +
                              test_files::kSmallSpecimenStages + R"(  - plugin: loading
    params: {stress: 0.6 MPa, duration: 600 s, ramp_time: 10 s, dt: 10 s}
  - plugin: postprocess
sweep:
  settings.seed: [5, 6]
  stages.loading.stress: [0.4 MPa, 0.8 MPa]
)";

int run(const fs::path& out, const std::string& extra, const std::string& threads = "--threads 1") {
  const std::string cmd = std::string(CREEPDEM_BINARY_DIR "/bin/creepdem run ") + (kDir / "p.yaml").string() +
                          " --out " + out.string() + " --quiet --no-snapshots --no-report " + threads + " " + extra +
                          " > " + (out.string() + ".log") + " 2>&1";
  return std::system(cmd.c_str());
}
// The member folders of the sweep in `out`, in order.
std::vector<fs::path> member_folders(const fs::path& out) {
  std::vector<fs::path> members;
  for (const auto& e : fs::directory_iterator(out))
    if (e.is_directory()) members.push_back(e.path());
  std::sort(members.begin(), members.end());
  return members;
}
// The sweep in `out` against `reference`: the same assembled files and member results, no cache left behind,
// and the members in order (seed 5 at 0.4 and 0.8 MPa, then seed 6 at both) taking the four preparation stages
// from the cache exactly when they are the second of their seed. Returns the member folders.
std::vector<fs::path> same_files_and_shared(const fs::path& out, const fs::path& reference) {
  BOOST_CHECK(slurp(out / "curves.csv") == slurp(reference / "curves.csv"));
  BOOST_CHECK(slurp(out / "sweep_summary.json") == slurp(reference / "sweep_summary.json"));
  BOOST_CHECK(!fs::exists(out / "specimen_cache"));
  const std::vector<fs::path> members = member_folders(out);
  BOOST_REQUIRE_EQUAL(members.size(), 4u);
  const size_t expected[4] = {0, 4, 0, 4};
  for (size_t k = 0; k < members.size(); ++k) {
    BOOST_TEST_CONTEXT(members[k].filename().string()) {
      BOOST_CHECK_EQUAL(stages_from_cache(members[k]), expected[k]);
      BOOST_CHECK_EQUAL(slurp(members[k] / "log.txt").find("taken from the specimen cache") != std::string::npos,
                        expected[k] > 0);
      BOOST_CHECK(results_without_timings(members[k]) == results_without_timings(reference / members[k].filename()));
    }
  }
  return members;
}
}  // namespace

BOOST_AUTO_TEST_CASE(shared_preparation_is_bit_identical_and_built_once) {
  fs::remove_all(kDir);
  fs::create_directories(kDir);
  std::ofstream(kDir / "p.yaml") << kPipeline;
  const fs::path cached = kDir / "cached", fresh = kDir / "fresh";
  BOOST_REQUIRE_EQUAL(run(cached, ""), 0);
  BOOST_REQUIRE_EQUAL(run(fresh, "--no-specimen-cache"), 0);

  const std::vector<fs::path> members = same_files_and_shared(cached, fresh);
  for (const auto& m : members) BOOST_CHECK_EQUAL(stages_from_cache(fresh / m.filename()), 0u);
  // The seeds give different specimens (the cache did not hand seed 6 the specimen of seed 5).
  BOOST_CHECK(results_without_timings(members[0])["particle_count"] != results_without_timings(members[2])["particle_count"] ||
              results_without_timings(members[0])["porosity"] != results_without_timings(members[2])["porosity"]);
}

BOOST_AUTO_TEST_CASE(kept_cache_is_reused_by_a_later_job) {
  // --specimen-cache DIR keeps the cache: a second job with the same preparation builds nothing.
  const fs::path keep = kDir / "kept", a = kDir / "job_a", b = kDir / "job_b";
  fs::remove_all(keep);
  BOOST_REQUIRE_EQUAL(run(a, "--specimen-cache " + keep.string()), 0);
  BOOST_CHECK(fs::exists(keep) && !fs::is_empty(keep));
  BOOST_REQUIRE_EQUAL(run(b, "--specimen-cache " + keep.string()), 0);
  for (const auto& e : fs::directory_iterator(b))
    if (e.is_directory()) BOOST_CHECK_EQUAL(stages_from_cache(e.path()), 4u);
  BOOST_CHECK(slurp(a / "curves.csv") == slurp(b / "curves.csv"));
  // A job at another thread count computes the same numbers (forces.cpp), so it takes the specimens kept by the
  // one-thread jobs and gives their curves to the bit.
  const fs::path c = kDir / "job_c";
  BOOST_REQUIRE_EQUAL(run(c, "--specimen-cache " + keep.string(), "--threads 2"), 0);
  const std::vector<fs::path> members = member_folders(c);
  BOOST_REQUIRE_EQUAL(members.size(), 4u);
  for (const auto& m : members) BOOST_CHECK_EQUAL(stages_from_cache(m), 4u);
  BOOST_CHECK(slurp(a / "curves.csv") == slurp(c / "curves.csv"));
}

BOOST_AUTO_TEST_CASE(two_jobs_give_the_serial_files_and_still_share) {
  // --threads 2 --jobs 2: two worker processes of one thread each, against the serial run at one thread above.
  const fs::path jobs = kDir / "jobs", serial = kDir / "cached";
  BOOST_REQUIRE(fs::exists(serial / "curves.csv"));  // from the first test case
  BOOST_REQUIRE_EQUAL(run(jobs, "--jobs 2", "--threads 2"), 0);
  for (const auto& m : same_files_and_shared(jobs, serial))
    BOOST_CHECK(slurp(m / "log.txt").find(", 1 threads") != std::string::npos);  // each worker's share: 2 / 2
}
