// Interrupted runs resume: a small real specimen pipeline (gradation, clumps, mortar_fill, contact_assignment,
// loading, postprocess) is run once uninterrupted, then killed (SIGKILL, SIGTERM) at random moments (two of them
// inside the loading stage, which checkpoints at its safe points: here every sample) and continued with --resume until it
// finishes; curves.csv and every result in summary.json (timings aside) must be identical to the uninterrupted
// run. The same for a seated start (loading's release_time), killed inside its loading stage; and a run on two
// threads, or one killed on one thread and resumed on two, ends as the one-thread run (a run's numbers do not
// depend on its thread count).
#define BOOST_TEST_MODULE resume
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <thread>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::slurp;
const fs::path kDir = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "resume";

const std::string kPipeline = std::string("name: resume_small\nsettings: {seed: 5, temperature_c: 40}\n") +
                              test_files::kSmallSpecimenStages + R"(  - plugin: loading
    params: {stress: 0.6 MPa, duration: 3 h, ramp_time: 10 s, dt: 10 s, safe_point_samples: 1}
  - plugin: postprocess
)";

// Starts `creepdem run` with `extra` arguments; returns the child's pid.
pid_t start(const fs::path& out, bool resume, bool checkpoint_every_safe_point = true,
            const fs::path& pipeline_file = kDir / "p.yaml", const char* threads = "1") {
  const std::string exe = CREEPDEM_BINARY_DIR "/bin/creepdem";
  const std::string pipeline = pipeline_file.string(), out_s = out.string();
  const pid_t pid = fork();
  if (pid == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    dup2(devnull, 1), dup2(devnull, 2);
    std::vector<const char*> argv{exe.c_str(), "run", pipeline.c_str(), "--out", out_s.c_str(), "--quiet",
                                  "--no-snapshots", "--no-report", "--threads", threads};
    // The interrupted runs write a checkpoint at every safe point of the loading stage; the reference run
    // keeps the default interval (60 s: none inside this short stage), so identical results also show that
    // writing checkpoints changes nothing.
    if (checkpoint_every_safe_point) argv.push_back("--checkpoint-interval"), argv.push_back("0");
    if (resume) argv.push_back("--resume");
    argv.push_back(nullptr);
    execv(exe.c_str(), const_cast<char* const*>(argv.data()));
    _exit(127);
  }
  return pid;
}
int wait_for(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}
std::string results_of(const fs::path& out) { return test_files::results_without_timings(out).dump(1); }
// The wall time of the first log line holding `what` ("[   t s] ...").
double seconds_at(const std::string& log, const std::string& what) {
  const size_t at = log.find(what);
  BOOST_REQUIRE(at != std::string::npos);
  return std::stod(log.substr(log.rfind('[', at) + 1));
}
}  // namespace

BOOST_AUTO_TEST_CASE(killed_runs_resume_to_identical_results) {
  fs::remove_all(kDir);
  fs::create_directories(kDir);
  std::ofstream(kDir / "p.yaml") << kPipeline;
  const auto t0 = std::chrono::steady_clock::now();
  BOOST_REQUIRE_EQUAL(wait_for(start(kDir / "reference", false, false)), 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // When the loading stage ran, from the reference's log ("[   t s] stage loading ... starts" / "... done in").
  const std::string log = slurp(kDir / "reference" / "log.txt");
  const double loading_from = seconds_at(log, "stage loading (loading"),
               loading_to = seconds_at(log, "stage loading done");
  BOOST_TEST_MESSAGE("uninterrupted run: " << wall << " s, loading from " << loading_from << " s to " << loading_to
                                           << " s");
  BOOST_TEST(!fs::exists(kDir / "reference" / "checkpoint.h5"));  // removed once the run is complete
  const std::string curves = slurp(kDir / "reference" / "curves.csv"), results = results_of(kDir / "reference");
  BOOST_REQUIRE(curves.size() > 200u);

  std::mt19937 rng(20261212);
  const int signals[] = {SIGKILL, SIGTERM, SIGKILL};
  int resumed_from_checkpoint = 0, resumed_inside_loading = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const fs::path out = kDir / ("killed" + std::to_string(trial));
    // Kill at a random moment of the run (trial 0), or of its loading stage (trials 1 and 2), then resume.
    const pid_t pid = start(out, false);
    const double at = trial == 0 ? std::uniform_real_distribution<double>(0.1, 0.7)(rng) * wall
                                 : std::uniform_real_distribution<double>(loading_from + 0.2 * (loading_to - loading_from),
                                                                          loading_from + 0.8 * (loading_to - loading_from))(rng);
    std::this_thread::sleep_for(std::chrono::duration<double>(at));
    kill(pid, signals[trial]);
    const int rc = wait_for(pid);
    BOOST_TEST_MESSAGE("trial " << trial << ": signal " << signals[trial] << " after " << at << " s, exit " << rc);
    resumed_from_checkpoint += fs::exists(out / "checkpoint.h5");
    if (rc != 0) BOOST_TEST(!fs::exists(out / "summary.json"));  // nothing half-written (rc 0: it had finished)
    BOOST_REQUIRE_EQUAL(wait_for(start(out, true)), 0);
    resumed_inside_loading += slurp(out / "log.txt").find("loading: resumed at t =") != std::string::npos;
    BOOST_TEST(slurp(out / "curves.csv") == curves, "trial " << trial);
    BOOST_TEST(results_of(out) == results, "trial " << trial);
    BOOST_TEST(!fs::exists(out / "checkpoint.h5"));
  }
  BOOST_TEST(resumed_from_checkpoint >= 1);  // at least one kill landed after a stage had been checkpointed
  BOOST_TEST_MESSAGE(resumed_inside_loading << " of 3 resumed inside the loading stage");
  BOOST_TEST(resumed_inside_loading >= 1);  // and one from a checkpoint inside the loading stage
}

// A seated start (loading's release_time) keeps what the release measured: a run killed inside the loading stage
// after the release resumes with the seated height as its zero and the seating's strain for postprocess, to
// identical results.
BOOST_AUTO_TEST_CASE(a_seated_start_resumes_to_identical_results) {
  const fs::path dir = kDir / "seated";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::string pipeline = kPipeline;
  const std::string params = "safe_point_samples: 1}";
  pipeline.replace(pipeline.find(params), params.size(),
                   "safe_point_samples: 1, release_time: 10 s, seating_fraction: 0.2}");
  std::ofstream(dir / "p.yaml") << pipeline;
  BOOST_REQUIRE_EQUAL(wait_for(start(dir / "reference", false, false, dir / "p.yaml")), 0);
  const std::string log = slurp(dir / "reference" / "log.txt");
  // When the release ended and the loading stage finished, from the reference's log.
  const double released = seconds_at(log, "loading: released for 10 s"), done = seconds_at(log, "stage loading done");
  // Killed halfway between (after the test's first safe points), then resumed.
  const pid_t pid = start(dir / "killed", false, true, dir / "p.yaml");
  std::this_thread::sleep_for(std::chrono::duration<double>(0.5 * (released + done)));
  kill(pid, SIGKILL);
  const int rc = wait_for(pid);
  BOOST_REQUIRE_EQUAL(wait_for(start(dir / "killed", true, true, dir / "p.yaml")), 0);
  const bool inside = slurp(dir / "killed" / "log.txt").find("loading: resumed at t =") != std::string::npos;
  BOOST_TEST_MESSAGE("seated: killed after " << 0.5 * (released + done) << " s (exit " << rc << "), released at "
                                             << released << " s, loading done at " << done
                                             << " s; resumed inside the loading stage: " << inside);
  BOOST_TEST(inside);  // the path under test: a checkpoint inside the loading stage, after the release
  const fs::path checkpoint = dir / "killed" / "checkpoint.h5";
  BOOST_TEST(slurp(dir / "killed" / "curves.csv") == slurp(dir / "reference" / "curves.csv"));
  BOOST_TEST(results_of(dir / "killed") == results_of(dir / "reference"));
  BOOST_TEST(!fs::exists(checkpoint));
}

// Thread counts: the pipeline run on two threads gives the one-thread run's curves and results to the bit (its
// packing, mortar_fill's explicit steps, included), and a one-thread run killed inside its loading stage goes on
// on two threads from its checkpoint to the same end.
BOOST_AUTO_TEST_CASE(runs_on_one_and_two_threads_and_a_resume_across_them_agree) {
  const fs::path dir = kDir / "threads";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "p.yaml") << kPipeline;
  BOOST_REQUIRE_EQUAL(wait_for(start(dir / "reference", false, false, dir / "p.yaml")), 0);
  const std::string curves = slurp(dir / "reference" / "curves.csv"), results = results_of(dir / "reference");
  BOOST_REQUIRE_EQUAL(wait_for(start(dir / "two", false, false, dir / "p.yaml", "2")), 0);
  auto threads_of = [](const fs::path& out) {
    return nlohmann::json::parse(slurp(out / "summary.json"))["provenance"]["threads"].get<int>();
  };
  BOOST_TEST(threads_of(dir / "two") == 2);
  BOOST_TEST(slurp(dir / "two" / "curves.csv") == curves);
  BOOST_TEST(results_of(dir / "two") == results);

  const std::string log = slurp(dir / "reference" / "log.txt");
  const double loading_from = seconds_at(log, "stage loading (loading"),
               loading_to = seconds_at(log, "stage loading done");
  const pid_t pid = start(dir / "killed", false, true, dir / "p.yaml");
  const double at = loading_from + 0.5 * (loading_to - loading_from);
  std::this_thread::sleep_for(std::chrono::duration<double>(at));
  kill(pid, SIGKILL);
  const int rc = wait_for(pid);
  BOOST_REQUIRE_EQUAL(wait_for(start(dir / "killed", true, true, dir / "p.yaml", "2")), 0);
  const std::string resumed = slurp(dir / "killed" / "log.txt");
  const bool inside = resumed.find("loading: resumed at t =") != std::string::npos;
  BOOST_TEST_MESSAGE("killed after " << at << " s (exit " << rc << "), resumed on 2 threads inside the loading stage: "
                                     << inside);
  BOOST_TEST(inside);
  BOOST_TEST(threads_of(dir / "killed") == 2);
  BOOST_TEST(slurp(dir / "killed" / "curves.csv") == curves);
  BOOST_TEST(results_of(dir / "killed") == results);
}
