// The pipeline reader and runner: every kind of bad file is refused with file, line and key; good files run
// and write their outputs; same seed gives identical curves; sweeps make one folder per member.
#define BOOST_TEST_MODULE pipeline
#include <boost/test/results_collector.hpp>
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/pipeline.hpp>
#include <creepdem/runner.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_files.hpp"

namespace fs = std::filesystem;
using namespace creepdem;

namespace {
const PluginRegistry& registry() {
  static PluginRegistry r(std::vector<fs::path>{CREEPDEM_PLUGIN_DIR, CREEPDEM_FIXTURE_DIR});
  return r;
}
fs::path scratch() {
  static fs::path d = [] {
    fs::path p = fs::temp_directory_path() / ("creepdem_test_pipeline_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}
// The scratch folder is removed after the suite when every test passed (kept to look at otherwise).
struct RemoveScratchWhenPassed {
  void teardown() {
    namespace ut = boost::unit_test;
    if (ut::results_collector.results(ut::framework::master_test_suite().p_id).passed()) fs::remove_all(scratch());
  }
};
BOOST_TEST_GLOBAL_FIXTURE(RemoveScratchWhenPassed);
fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}
using test_files::slurp;
// The error message load_pipeline gives for `text` ("" when it loads).
std::string error_of(const std::string& text, const Overrides& o = {}) {
  const fs::path p = write("bad.yaml", text);
  try {
    load_pipeline(p, registry(), o);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}
bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

const std::string kGood = R"(name: good
settings: {seed: 7, temperature_c: 40}
stages:
  - plugin: fixture_source
    params:
      stress: 0.6 MPa
      length: 2 mm
      count: 4
  - plugin: fixture_sink
)";
}  // namespace

BOOST_AUTO_TEST_CASE(good_file_resolves_with_units_converted) {
  const Pipeline p = load_pipeline(write("good.yaml", kGood), registry());
  BOOST_REQUIRE_EQUAL(p.stages.size(), 2u);
  BOOST_TEST(p.seed == 7u);
  BOOST_TEST(p.stages[0].params.numbers[0] == 6e5, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(p.stages[0].params.numbers[1] == 2e-3, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(p.stages[0].params.texts[3] == "simulated");  // default filled in
  const std::string y = resolved_yaml(p);
  BOOST_TEST(contains(y, "label: simulated"));
  BOOST_TEST(contains(y, "stress: 600000"));
}

BOOST_AUTO_TEST_CASE(malformed_yaml_names_line) {
  const std::string e = error_of("name: x\nstages:\n  - plugin: fixture_source\n    params: {stress: [1, 2\n");
  BOOST_TEST(contains(e, "bad.yaml:"));
  BOOST_TEST(contains(e, "malformed YAML"));
}

BOOST_AUTO_TEST_CASE(unknown_stage_suggests_nearest) {
  const std::string e = error_of("name: x\nstages:\n  - plugin: fixture_sourse\n");
  BOOST_TEST(contains(e, "bad.yaml:3"));
  BOOST_TEST(contains(e, "did you mean 'fixture_source'"));
}

BOOST_AUTO_TEST_CASE(unknown_key_names_line_and_key) {
  const std::string e = error_of("name: x\nstages:\n  - plugin: fixture_source\n    params:\n      stres: 1 MPa\n");
  BOOST_TEST(contains(e, "bad.yaml:5"));
  BOOST_TEST(contains(e, "'stres'"));
  BOOST_TEST(contains(e, "did you mean 'stress'"));
  BOOST_TEST(contains(error_of("name: x\nstagez: []\n"), "unknown key 'stagez'"));
  BOOST_TEST(contains(error_of("name: x\nsettings: {sed: 1}\nstages: []\n"), "did you mean 'seed'"));
}

BOOST_AUTO_TEST_CASE(wrong_type_out_of_range_and_unit_mismatch) {
  const std::string base = "name: x\nstages:\n  - plugin: fixture_source\n    params:\n      ";
  std::string e = error_of(base + "stress: high\n");
  BOOST_TEST(contains(e, "bad.yaml:5"));
  BOOST_TEST(contains(e, "must be a number"));
  e = error_of(base + "stress: -3 MPa\n");
  BOOST_TEST(contains(e, "out of range"));
  e = error_of(base + "stress: 3 h\n");
  BOOST_TEST(contains(e, "cannot be converted to 'Pa'"));
  e = error_of(base + "count: .nan\n");
  BOOST_TEST(!e.empty());
  e = error_of(base + "stress: [1, 2]\n");
  BOOST_TEST(contains(e, "got a list"));
}

// settings.quasi_static_spin_tie (the quasi-static solver's tie on rotations, for studies of its effect): unset by
// default, read from the file or --set, written to resolved.yaml, refused outside [0, 1] or when not a number.
BOOST_AUTO_TEST_CASE(quasi_static_spin_tie_setting) {
  const fs::path good = write("good.yaml", kGood);
  BOOST_TEST(!load_pipeline(good, registry()).quasi_static_spin_tie.has_value());
  const Pipeline p = load_pipeline(good, registry(), {{"settings.quasi_static_spin_tie", "1e-7"}});
  BOOST_REQUIRE(p.quasi_static_spin_tie.has_value());
  BOOST_TEST(*p.quasi_static_spin_tie == 1e-7);
  BOOST_TEST(contains(resolved_yaml(p), "quasi_static_spin_tie: 1e-07"));
  std::string e = error_of("name: x\nsettings: {quasi_static_spin_tie: 2}\nstages: []\n");
  BOOST_TEST(contains(e, "bad.yaml:2"));
  BOOST_TEST(contains(e, "settings.quasi_static_spin_tie = '2' must be a number within [0, 1]"));
  e = error_of(kGood, {{"settings.quasi_static_spin_tie", "weak"}});
  BOOST_TEST(contains(e, "'weak' must be a number"));
}

BOOST_AUTO_TEST_CASE(chain_check_refuses_missing_input) {
  const std::string e = error_of("name: x\nstages:\n  - plugin: fixture_sink\n  - plugin: fixture_source\n");
  BOOST_TEST(contains(e, "bad.yaml:3"));
  BOOST_TEST(contains(e, "reads 'thing'"));
  BOOST_TEST(contains(e, "fixture_source"));
}

BOOST_AUTO_TEST_CASE(duplicate_names_and_bad_overrides) {
  BOOST_TEST(contains(error_of("name: x\nstages:\n  - plugin: fixture_source\n  - plugin: fixture_source\n"),
                      "two stages are named"));
  BOOST_TEST(contains(error_of(kGood, {{"stages.fixture_sourc.stress", "1"}}), "no stage named 'fixture_sourc'"));
  BOOST_TEST(contains(error_of(kGood, {{"stages.fixture_source.stress", "-1"}}), "out of range"));
  BOOST_CHECK_THROW(parse_override("no_equals_sign"), Error);
  const auto o = parse_override("stages.loading.stress=0.8 MPa");
  BOOST_TEST(o.first == "stages.loading.stress");
  BOOST_TEST(o.second == "0.8 MPa");
}

BOOST_AUTO_TEST_CASE(run_writes_outputs_and_is_reproducible) {
  const fs::path file = write("good.yaml", kGood);
  RunOptions opt;
  opt.quiet = true;
  opt.out_dir = scratch() / "run_a";
  run_pipeline_file(file, registry(), {}, opt);
  for (const char* f : {"resolved.yaml", "summary.json", "curves.csv", "results.h5", "log.txt"})
    BOOST_TEST(fs::exists(opt.out_dir / f), f);
  const std::string curves = slurp(opt.out_dir / "curves.csv");
  BOOST_TEST(curves.rfind("curve,time_s,stress_mpa,temperature_c,strain\n", 0) == 0u);
  BOOST_TEST(contains(slurp(opt.out_dir / "summary.json"), "\"thing_sum\": 600000.00"));
  opt.out_dir = scratch() / "run_b";
  run_pipeline_file(file, registry(), {}, opt);
  BOOST_TEST(slurp(opt.out_dir / "curves.csv") == curves);  // same seed: identical, bit for bit
  opt.out_dir = scratch() / "run_c";
  run_pipeline_file(file, registry(), {{"settings.seed", "8"}}, opt);
  BOOST_TEST(slurp(opt.out_dir / "curves.csv") != curves);
}

BOOST_AUTO_TEST_CASE(failing_stage_leaves_no_results) {
  const fs::path file = write("fails.yaml", kGood + "    params: {fail: 1}\n");
  RunOptions opt;
  opt.quiet = true;
  opt.out_dir = scratch() / "run_fail";
  try {
    run_pipeline_file(file, registry(), {}, opt);
    BOOST_FAIL("expected an error");
  } catch (const Error& e) {
    BOOST_TEST(contains(e.what(), "fails.yaml:9"));
    BOOST_TEST(contains(e.what(), "asked to fail"));
  }
  BOOST_TEST(!fs::exists(opt.out_dir / "summary.json"));
  BOOST_TEST(!fs::exists(opt.out_dir / "curves.csv"));
  BOOST_TEST(fs::exists(opt.out_dir / "log.txt"));
}

BOOST_AUTO_TEST_CASE(sweep_runs_every_member) {
  const fs::path file = write("sweep.yaml", kGood + "sweep:\n  stages.fixture_source.stress: [0.4 MPa, 0.8 MPa]\n"
                                                    "  settings.seed: [1, 2]\n");
  RunOptions opt;
  opt.quiet = true;
  opt.out_dir = scratch() / "sweep";
  const RunSummary r = run_pipeline_file(file, registry(), {}, opt);
  BOOST_TEST(r.members == 4u);
  BOOST_TEST(fs::exists(opt.out_dir / "001_stress=0.4MPa_seed=1" / "curves.csv"));
  BOOST_TEST(fs::exists(opt.out_dir / "004_stress=0.8MPa_seed=2" / "summary.json"));
  const std::string all = slurp(opt.out_dir / "curves.csv");
  BOOST_TEST(contains(all, "002_stress=0.4MPa_seed=2/simulated,"));
  BOOST_TEST(contains(slurp(opt.out_dir / "sweep_summary.json"), "\"stress_pa\": 800000"));
}

BOOST_AUTO_TEST_CASE(unwritable_output_folder_is_refused) {
  BOOST_CHECK_THROW(ensure_writable_dir("/proc/creepdem_cannot_exist"), Error);
}

// Regression: a pipeline without a report section once emitted "report:" with no value, which swallowed the
// following sweep key and made the resolved file unreadable by `creepdem report`.
BOOST_AUTO_TEST_CASE(resolved_yaml_without_report_keeps_sweep) {
  const Pipeline p = load_pipeline(
      write("sweep_noreport.yaml", kGood + "sweep:\n  stages.fixture_source.stress: [0.4 MPa, 0.8 MPa]\n"), registry());
  const YAML::Node back = YAML::Load(resolved_yaml(p));
  BOOST_TEST(!back["report"]);
  BOOST_REQUIRE(back["sweep"].IsMap());
  BOOST_TEST(back["sweep"]["stages.fixture_source.stress"].size() == 2u);
}
