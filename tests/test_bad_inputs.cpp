// A catalogue of bad inputs, each run through the real creepdem binary as a user would run it. For every one
// the contract is: a non-zero exit (2, creepdem's "your input is wrong"), never a signal; exactly one line on
// stderr, "creepdem: error: ...", that names the file, the line where there is one, and the key; and after a
// failed `run`, no results in the output folder (no summary.json, curves.csv or results.h5).
// Cases marked known_bug fail that contract today: they still run and are reported, but are not asserted
// (see the report to the lead for the fix); remove the mark when the fix lands and the case passes.
#define BOOST_TEST_MODULE bad_inputs
#include <boost/test/results_collector.hpp>
#include <boost/test/unit_test.hpp>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "test_files.hpp"

extern char** environ;
namespace fs = std::filesystem;

namespace {

// ---- the child process ------------------------------------------------------------------------------------

struct Outcome {
  bool signaled = false;
  int signal = 0;
  int exit_code = -1;
  std::string out, err;
};

using test_files::slurp;

// Runs creepdem with stdin from /dev/null and stdout/stderr captured in files of `dir`. posix_spawn, not
// system(): a shell in between would turn a crash into an exit code and hide the signal. The child's
// environment is ours minus CREEPDEM_PLUGIN_PATH, so only the folders a case names are searched.
Outcome run_creepdem(const std::vector<std::string>& args, const fs::path& dir) {
  const std::string exe = CREEPDEM_BINARY_DIR "/bin/creepdem";
  const std::string out_file = (dir / "stdout.txt").string(), err_file = (dir / "stderr.txt").string();
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<std::string> argv_text{exe};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<char*> env;
  for (char** e = environ; *e; ++e)
    if (std::strncmp(*e, "CREEPDEM_PLUGIN_PATH=", 21) != 0) env.push_back(*e);
  env.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), env.data());
  posix_spawn_file_actions_destroy(&fa);
  BOOST_REQUIRE_MESSAGE(rc == 0, "cannot start " << exe << ": " << std::strerror(rc));
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) BOOST_REQUIRE(errno == EINTR);
  Outcome o;
  o.signaled = WIFSIGNALED(status);
  o.signal = o.signaled ? WTERMSIG(status) : 0;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  o.out = slurp(out_file);
  o.err = slurp(err_file);
  return o;
}

std::vector<std::string> nonempty_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (l.find_first_not_of(" \t\r") != std::string::npos) out.push_back(l);
  return out;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) s.replace(at, from.size(), to);
  return s;
}

fs::path scratch() {
  static const fs::path d = [] {
    const fs::path p = fs::temp_directory_path() / ("creepdem_test_bad_inputs_" + std::to_string(::getpid()));
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
  }();
  return d;
}

// ---- the catalogue ------------------------------------------------------------------------------------------

enum class Expect {
  kError,    // exit 2 with one "creepdem: error:" line
  kWarning,  // `creepdem plugins`: exit 0, the bad library reported as a warning, the others still listed
  kUsage,    // refused by the argument parser (CLI11): its own message format and exit code
};

struct BadInput {
  std::string id;                    // unique; names the case folder {dir} and the pipeline file {file}
  std::string kind;                  // the kind of bad input, for the count
  std::vector<std::string> args;     // the command line; {file}, {dir} and {fixtures} are expanded
  std::string yaml;                  // written to {file} (nothing written when empty)
  std::string line_of;               // the message must name {file}:<n>, n the first yaml line containing
                                     // this text ("*": some line; empty: no line to name)
  std::vector<std::string> expect;   // further fragments the message must contain (key, hint, reason)
  std::function<void(const fs::path&)> setup = nullptr;  // makes the files the case needs in {dir}
  Expect outcome = Expect::kError;
  std::string known_bug = "";        // non-empty: fails today for this reason; reported, not asserted
  std::vector<std::string> result_free = {"out"};  // folders (in {dir}) that must hold no result afterwards
};

const char* kFixtures = CREEPDEM_FIXTURE_DIR;

// Validate and run, the two commands that read a pipeline; the fixtures folder is on the plugin path.
std::vector<std::string> validate(std::vector<std::string> extra = {}) {
  std::vector<std::string> a{"--plugin-path", "{fixtures}", "validate", "{file}"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}
std::vector<std::string> run(std::vector<std::string> extra = {}) {
  // One thread: OpenMP threads that wait by spinning make a run many times slower on a shared machine.
  std::vector<std::string> a{"--plugin-path", "{fixtures}", "run", "{file}", "--out", "{dir}/out", "--quiet",
                             "--no-snapshots", "--threads", "1"};
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Two fixture stages (tests/stage_fixtures): the smallest pipeline that runs.
const std::string kFixtureStages =
    "stages:\n"
    "  - plugin: fixture_source\n"
    "    params: {stress: 0.6 MPa, length: 2 mm}\n"
    "  - plugin: fixture_sink\n";
const std::string kFixturePipeline = "name: fixtures\n" + kFixtureStages;

// The real specimen stages, small enough for a stage after them to run within seconds: a box four mortar
// spheres wide, 1% coarse aggregate (a handful of clumps), a fast packing schedule.
std::string specimen(const std::string& mortar_fill_params =
                         "{float_passes: 1, min_contacts: 0, relax_steps: 200, press_updates: 2, press_chunks: 2}") {
  return "name: small_specimen\n"
         "settings: {seed: 3, temperature_c: 40}\n"
         "stages:\n"
         "  - plugin: gradation\n"
         "    params: {sieves: \"2.36:100,1.18:99,0.075:16.9\", lx: 10 mm, ly: 10 mm, lz: 10 mm, mortar_diameter: 2.5 mm}\n"
         "  - plugin: clumps\n"
         "  - plugin: mortar_fill\n"
         "    params: " + mortar_fill_params + "\n";
}
// ... followed by contact_assignment with `params` (a flow mapping).
std::string with_contacts(const std::string& params) {
  return specimen() + "  - plugin: contact_assignment\n    params: " + params + "\n";
}
// One real stage entry with one parameter line: most range checks need nothing else (the parameters are
// checked before the chain of stages).
std::string one_stage(const std::string& plugin, const std::string& param_line) {
  return "name: one_stage\nstages:\n  - plugin: " + plugin + "\n    params:\n      " + param_line + "\n";
}

// Random bytes under a plugin's name: the loader must refuse it without crashing.
void write_corrupt_plugin(const fs::path& dir) {
  fs::create_directories(dir / "plugins");
  std::ofstream f(dir / "plugins" / "libcreepdem_x.so", std::ios::binary);
  std::mt19937 rng(20240611);
  for (int k = 0; k < 4096; ++k) f.put(char(rng() & 0xff));
}
// A real library built against another ABI major version (tests/test_plugins, bad_plugin.c).
void copy_wrong_abi_plugin(const fs::path& dir) {
  const fs::path lib = fs::path(CREEPDEM_TEST_PLUGIN_DIR) / "libcreepdem_bad_wrong_major.so";
  BOOST_REQUIRE_MESSAGE(fs::exists(lib), lib << " is missing: build the test_plugin_bad_wrong_major target");
  fs::create_directories(dir / "plugins");
  fs::copy_file(lib, dir / "plugins" / lib.filename(), fs::copy_options::overwrite_existing);
}

std::vector<BadInput> catalogue() {
  std::vector<BadInput> c;
  const std::string base = "name: x\nstages:\n  - plugin: fixture_source\n    params:\n      ";

  // -- malformed YAML
  c.push_back({"yaml_unclosed_flow", "malformed YAML", validate(),
               "name: x\nstages:\n  - plugin: fixture_source\n    params: {stress: [1, 2\n", "*", {"malformed YAML"}});
  c.push_back({"yaml_tab_indent", "malformed YAML", validate(), "name: x\nstages:\n\t- plugin: fixture_source\n", "*",
               {"malformed YAML"}});
  c.push_back({"yaml_bad_indent", "malformed YAML", validate(),
               "name: x\nstages:\n  - plugin: fixture_source\n   params: {stress: 1 MPa}\n", "*", {"malformed YAML"}});
  c.push_back({"yaml_not_a_mapping", "malformed YAML", validate(), "- plugin: fixture_source\n", "",
               {"expected a mapping"}});
  c.push_back({"yaml_only_a_comment", "malformed YAML", validate(), "# nothing here\n", "", {"expected a mapping"}});
  c.push_back({"yaml_duplicate_key", "malformed YAML", validate(),
               kFixturePipeline + "stages:\n  - plugin: fixture_sink\n", "stages:\n  - plugin: fixture_sink",
               {"'stages'"}, nullptr, Expect::kError});

  // -- unknown names: each message suggests the nearest name
  c.push_back({"unknown_stage_plugin", "unknown name", validate(),
               "name: x\nstages:\n  - plugin: fixture_sourse\n", "fixture_sourse",
               {"'fixture_sourse'", "did you mean 'fixture_source'"}});
  c.push_back({"unknown_real_plugin", "unknown name", validate(), "name: x\nstages:\n  - plugin: gradaton\n",
               "gradaton", {"'gradaton'", "did you mean 'gradation'"}});
  c.push_back({"unknown_parameter", "unknown name", validate(), one_stage("gradation", "mortar_diametr: 1 mm"),
               "mortar_diametr", {"'mortar_diametr'", "did you mean 'mortar_diameter'"}});
  c.push_back({"unknown_top_key", "unknown name", validate(), "name: x\nstagez: []\n", "stagez",
               {"'stagez'", "did you mean 'stages'"}});
  c.push_back({"unknown_settings_key", "unknown name", validate(), "name: x\nsettings: {sed: 1}\n" + kFixtureStages,
               "sed", {"'sed'", "did you mean 'seed'"}});
  c.push_back({"unknown_stage_entry_key", "unknown name", validate(),
               "name: x\nstages:\n  - plugin: fixture_source\n    parms: {stress: 1 MPa}\n", "parms",
               {"'parms'", "did you mean 'params'"}});
  c.push_back({"unknown_fidelity_level", "unknown name", validate(),
               kFixturePipeline + "fidelity:\n  quik: {stages.fixture_source.count: 2}\n", "quik",
               {"'quik'", "did you mean 'quick'"}});
  c.push_back({"contact_plugin_as_stage", "unknown name", validate(), "name: x\nstages:\n  - plugin: burgers\n",
               "burgers", {"'burgers' is not a stage plugin"}});
  c.push_back({"unknown_contact_model", "unknown name", run(), with_contacts("{wall_model: lineer}"),
               "plugin: contact_assignment", {"'lineer'", "did you mean 'linear'"}});
  c.push_back({"unknown_contact_parameter", "unknown name", run(),
               with_contacts("{aggregate_aggregate_params: \"k_nn=1e6\"}"), "plugin: contact_assignment",
               {"'k_nn'", "did you mean 'k_n'"}});

  // -- wrong type
  c.push_back({"number_is_text", "wrong type", validate(), one_stage("gradation", "lx: wide"), "lx: wide",
               {"'lx'", "must be a number"}});
  c.push_back({"number_is_list", "wrong type", validate(), one_stage("gradation", "lx: [1, 2]"), "lx:",
               {"'lx'", "got a list"}});
  c.push_back({"number_is_mapping", "wrong type", validate(), one_stage("gradation", "lx: {a: 1}"), "lx:",
               {"'lx'", "got a mapping"}});
  c.push_back({"params_is_list", "wrong type", validate(), "name: x\nstages:\n  - plugin: gradation\n    params: [1, 2]\n",
               "params:", {"'params'", "must be a mapping"}});
  c.push_back({"stages_is_mapping", "wrong type", validate(), "name: x\nstages: {plugin: gradation}\n", "stages:",
               {"'stages' must be a list"}});
  c.push_back({"wrong_unit", "wrong type", validate(), one_stage("gradation", "lx: 3 h"), "lx:",
               {"'lx'", "cannot be converted to 'm'"}});
  c.push_back({"unknown_unit", "wrong type", validate(), one_stage("gradation", "lx: 3 furlongs"), "lx:",
               {"'lx'", "unknown unit 'furlongs'"}});
  c.push_back({"seed_is_text", "wrong type", validate(), "name: x\nsettings: {seed: abc}\n" + kFixtureStages,
               "settings:", {"settings.seed"}});
  c.push_back({"fidelity_unknown_value", "wrong type", validate(),
               "name: x\nsettings: {fidelity: fast}\n" + kFixtureStages, "", {"'fast'", "quick"}});
  c.push_back({"name_is_list", "wrong type", validate(), "name: [a, b]\n" + kFixtureStages, "name:",
               {"'name'"}, nullptr, Expect::kError});
  c.push_back({"plugin_is_mapping", "wrong type", validate(), "name: x\nstages:\n  - plugin: {fixture_source: 1}\n",
               "plugin:", {"'plugin'"}, nullptr, Expect::kError});
  c.push_back({"key_is_list", "wrong type", validate(), "name: x\n[a, b]: 1\n" + kFixtureStages, "[a, b]",
               {"unknown key"}, nullptr, Expect::kError});

  c.push_back({"settings_is_scalar", "wrong type", validate(), "name: x\nsettings: 5\n" + kFixtureStages, "settings:",
               {"'settings' must be a mapping"}, nullptr, Expect::kError});
  c.push_back({"set_into_scalar_params", "wrong type", validate({"--set", "stages.fixture_source.count=2"}),
               "name: x\nstages:\n  - plugin: fixture_source\n    params: 7\n", "params:", {"'params'"}, nullptr,
               Expect::kError});
  c.push_back({"fidelity_into_scalar_stage", "wrong type", validate(),
               "name: x\nsettings: {fidelity: quick}\nfidelity:\n  quick: {stages.fixture_source.count: 2}\n"
               "stages:\n  - just a scalar\n  - plugin: fixture_source\n",
               "just a scalar", {"stage #1"}, nullptr, Expect::kError});
  c.push_back({"unit_exponent_wraps", "wrong type", validate(), one_stage("gradation", "lx: 0.04 m^4294967297"), "lx:",
               {"'lx'", "exponent"}, nullptr, Expect::kError});

  // -- missing required parts
  c.push_back({"missing_stages", "missing required", validate(), "name: x\nsettings: {seed: 1}\n", "",
               {"missing 'stages'"}});
  c.push_back({"stage_without_plugin", "missing required", validate(),
               "name: x\nstages:\n  - params: {stress: 1 MPa}\n", "- params", {"has no 'plugin'"}});
  c.push_back({"missing_contact_parameter", "missing required", run(),
               with_contacts("{aggregate_aggregate_model: burgers, aggregate_aggregate_params: \"k_mn=1e6\"}"),
               "plugin: contact_assignment", {"missing required parameter", "'c_mn'", "'burgers'"}});
  c.push_back({"chain_missing_input", "missing required", validate(), "name: x\nstages:\n  - plugin: fixture_sink\n",
               "fixture_sink", {"reads 'thing'", "fixture_source"}});

  // -- negative or zero stiffness, viscosity, size, duration
  c.push_back({"negative_size", "negative or zero", validate(), one_stage("gradation", "lx: -40 mm"), "lx:",
               {"'lx'", "out of range"}});
  c.push_back({"zero_size", "negative or zero", validate(), one_stage("gradation", "mortar_diameter: 0"),
               "mortar_diameter:", {"'mortar_diameter'", "out of range"}});
  c.push_back({"negative_stiffness", "negative or zero", validate(), one_stage("mortar_fill", "k_n: -1e6 N/m"),
               "k_n:", {"'k_n'", "out of range"}});
  c.push_back({"zero_stiffness", "negative or zero", validate(), one_stage("mortar_fill", "k_n: 0"), "k_n:",
               {"'k_n'", "out of range"}});
  c.push_back({"negative_viscosity", "negative or zero", validate(),
               one_stage("contact_assignment", "eta1: -2.52e6 MPa*s"), "eta1:", {"'eta1'", "out of range"}});
  c.push_back({"negative_stress", "negative or zero", validate(), one_stage("loading", "stress: -0.7 MPa"), "stress:",
               {"'stress'", "out of range"}});
  c.push_back({"negative_duration", "negative or zero", validate(), one_stage("loading", "duration: -3 h"),
               "duration:", {"'duration'", "out of range"}});
  c.push_back({"zero_ramp_time", "negative or zero", validate(), one_stage("loading", "ramp_time: 0 s"), "ramp_time:",
               {"'ramp_time'", "out of range"}});
  c.push_back({"zero_time_step", "negative or zero", validate(), one_stage("loading", "dt: -1"), "dt:",
               {"'dt'", "out of range"}});
  c.push_back({"burgers_negative_stiffness", "negative or zero", run(),
               with_contacts("{mortar_mortar_params: \"k_mn=-2e6\"}"), "plugin: contact_assignment",
               {"'k_mn'", "'burgers'", "out of range"}});
  c.push_back({"burgers_zero_viscosity", "negative or zero", run(), with_contacts("{mortar_mortar_params: \"c_mn=0\"}"),
               "plugin: contact_assignment", {"'c_mn'", "'burgers'", "out of range"}});
  c.push_back({"linear_negative_stiffness", "negative or zero", run(), with_contacts("{wall_params: \"k_n=-5\"}"),
               "plugin: contact_assignment", {"'k_n'", "'platen'", "out of range"}});

  // -- NaN and infinity
  c.push_back({"nan_parameter", "NaN or infinity", validate(), one_stage("gradation", "lx: .nan"), "lx:", {"'lx'"}});
  c.push_back({"nan_text_parameter", "NaN or infinity", validate(), one_stage("gradation", "lx: nan m"), "lx:", {"'lx'"}});
  c.push_back({"inf_parameter", "NaN or infinity", validate(), one_stage("gradation", "lz: .inf"), "lz:", {"'lz'"}});
  c.push_back({"overflow_parameter", "NaN or infinity", validate(), one_stage("gradation", "lz: 1e999 m"), "lz:",
               {"'lz'"}});
  c.push_back({"nan_by_set", "NaN or infinity", validate({"--set", "stages.gradation.lx=nan"}),
               one_stage("gradation", "ly: 40 mm"), "", {"'lx'"}});
  c.push_back({"nan_temperature", "NaN or infinity", validate(),
               "name: x\nsettings: {temperature_c: .nan}\n" + kFixtureStages, "temperature_c",
               {"temperature_c"}, nullptr, Expect::kError});
  c.push_back({"nan_contact_parameter", "NaN or infinity", run(), with_contacts("{mortar_mortar_params: \"k_mn=nan\"}"),
               "plugin: contact_assignment", {"'k_mn'"}});
  c.push_back({"inf_contact_parameter", "NaN or infinity", run(), with_contacts("{wall_params: \"k_n=inf\"}"),
               "plugin: contact_assignment", {"'k_n'"}});

  // -- gradation tables, Weibull, porosity: checked when the stage runs
  c.push_back({"sieves_not_increasing", "gradation", run(),
               one_stage("gradation", "sieves: \"2.36:100,1.18:78.1,0.6:80,0.3:38.3\""), "plugin: gradation",
               {"'sieves'", "0.6"}});
  c.push_back({"sieves_not_numbers", "gradation", run(), one_stage("gradation", "sieves: \"2.36:100,1.18:lots\""),
               "plugin: gradation", {"'sieves'", "lots"}});
  c.push_back({"sieves_over_100_percent", "gradation", run(), one_stage("gradation", "sieves: \"2.36:120,1.18:78.1\""),
               "plugin: gradation", {"'sieves'", "120"}});
  c.push_back({"coarse_range_inverted", "gradation", run(),
               "name: x\nstages:\n  - plugin: gradation\n    params: {coarse_min: 2 mm, coarse_max: 1.5 mm}\n",
               "plugin: gradation", {"coarse_max", "coarse_min"}});
  c.push_back({"weibull_negative_m", "Weibull m <= 0", validate(), one_stage("weibull", "m: -2"), "m:",
               {"'m'", "out of range"}});
  c.push_back({"weibull_zero_m", "Weibull m <= 0", run(),
               with_contacts("{}") + "  - plugin: weibull\n    params: {m: 0}\n", "plugin: weibull",
               {"homogeneity m must be > 0"}});
  // Table 1's coarse aggregate alone fills about 17% of the box: a 90% porosity cannot be reached.
  c.push_back({"porosity_unreachable", "porosity", run(),
               "name: x\nstages:\n  - plugin: gradation\n    params: {lx: 10 mm, ly: 10 mm, lz: 10 mm}\n"
               "  - plugin: clumps\n  - plugin: mortar_fill\n    params: {porosity: 0.9}\n",
               "plugin: mortar_fill",
               {"porosity 0.9", "solid"}});
  c.push_back({"porosity_out_of_range", "porosity", validate(), one_stage("mortar_fill", "porosity: 0.95"),
               "porosity:", {"'porosity'", "out of range"}});

  // -- output folder that cannot be written
  c.push_back({"out_under_regular_file", "output folder",
               {"--plugin-path", "{fixtures}", "run", "{file}", "--out", "{dir}/blocker/out", "--quiet"},
               kFixturePipeline, "", {"{dir}/blocker/out", "cannot be created"},
               [](const fs::path& d) { std::ofstream(d / "blocker") << "a regular file\n"; }});

  // -- plugin libraries that are corrupt, of the wrong ABI, or throw
  c.push_back({"corrupt_plugin_listing", "plugin library", {"--plugin-path", "{dir}/plugins", "{fixtures}", "plugins"},
               "", "", {"libcreepdem_x.so", "cannot be opened"}, write_corrupt_plugin, Expect::kWarning});
  c.push_back({"corrupt_plugin_used", "plugin library", {"--plugin-path", "{dir}/plugins", "validate", "{file}"},
               "name: x\nstages:\n  - plugin: x\n", "plugin: x", {"'x'", "libcreepdem_x.so"}, write_corrupt_plugin,
               Expect::kError});
  c.push_back({"wrong_abi_listing", "plugin library", {"--plugin-path", "{dir}/plugins", "{fixtures}", "plugins"}, "",
               "", {"libcreepdem_bad_wrong_major.so", "same major version"}, copy_wrong_abi_plugin, Expect::kWarning});
  c.push_back({"wrong_abi_used", "plugin library", {"--plugin-path", "{dir}/plugins", "validate", "{file}"},
               "name: x\nstages:\n  - plugin: bad_wrong_major\n", "plugin: bad_wrong_major",
               {"'bad_wrong_major'", "same major version"}, copy_wrong_abi_plugin, Expect::kError});
  c.push_back({"throwing_stage", "plugin library", run(), kFixturePipeline + "    params: {fail: 1}\n",
               "plugin: fixture_sink", {"'fixture_sink'", "asked to fail"}});
  c.push_back({"throwing_stage_in_sweep", "plugin library", run(),
               kFixturePipeline + "sweep:\n  stages.fixture_sink.fail: [0, 1]\n", "plugin: fixture_sink",
               {"'fixture_sink'", "asked to fail"}, nullptr, Expect::kError, "", {"out", "out/002_fail=1"}});

  // -- --set with a bad path or form
  c.push_back({"set_unknown_stage", "--set", validate({"--set", "stages.fixture_sorce.count=2"}), kFixturePipeline, "",
               {"--set stages.fixture_sorce.count=2", "'fixture_sorce'", "did you mean 'fixture_source'"}});
  c.push_back({"set_unknown_parameter", "--set", validate({"--set", "stages.fixture_source.cout=2"}), kFixturePipeline,
               "", {"'cout'", "did you mean 'count'"}});
  c.push_back({"set_unknown_settings_key", "--set", validate({"--set", "settings.sed=2"}), kFixturePipeline, "",
               {"'sed'", "did you mean 'seed'"}});
  c.push_back({"set_bad_head", "--set", validate({"--set", "stage.fixture_source.count=2"}), kFixturePipeline, "",
               {"'stage.fixture_source.count'", "settings.<key> or stages.<stage>.<param>"}});
  c.push_back({"set_stage_without_param", "--set", validate({"--set", "stages.fixture_source=2"}), kFixturePipeline,
               "", {"'stages.fixture_source'", "stages.<stage>.<param>"}});
  c.push_back({"set_without_equals", "--set", validate({"--set", "stages.fixture_source.count"}), kFixturePipeline, "",
               {"'stages.fixture_source.count'", "key.path=value"}});
  c.push_back({"set_empty_key", "--set", validate({"--set", "=2"}), kFixturePipeline, "", {"'=2'", "key.path=value"}});
  c.push_back({"set_out_of_range", "--set", validate({"--set", "stages.fixture_source.count=0"}), kFixturePipeline, "",
               {"'count'", "out of range"}});

  // -- sweeps, studies, the file itself
  c.push_back({"sweep_empty_list", "sweep or study", validate(),
               kFixturePipeline + "sweep:\n  stages.fixture_source.stress: []\n", "stages.fixture_source.stress: []",
               {"'stages.fixture_source.stress'", "non-empty list"}});
  c.push_back({"sweep_bad_member", "sweep or study", validate(),
               kFixturePipeline + "sweep:\n  stages.fixture_source.stress: [1 MPa, -1 MPa]\n", "",
               {"'stress'", "out of range"}});
  c.push_back({"study_missing_file", "sweep or study", validate(), "name: paper\nstudies: [no_such_study.yaml]\n", "",
               {"no_such_study.yaml", "cannot be read"}});
  c.push_back({"duplicate_stage_names", "sweep or study", validate(),
               "name: x\nstages:\n  - plugin: fixture_source\n  - plugin: fixture_source\n", "*",
               {"'fixture_source'", "two stages"}});
  c.push_back({"pipeline_file_missing", "sweep or study", {"validate", "{dir}/no_such_pipeline.yaml"}, "", "",
               {"no_such_pipeline.yaml"}, nullptr, Expect::kUsage});

  // -- the discrepancy section (model criticism on the DEM): its files and curve names are checked up front
  const auto discrepancy_files = [](const fs::path& dir) {
    std::ofstream(dir / "m.csv") << "curve,time_s,stress_mpa,temperature_c,strain\n"
                                    "a,0,0.6,40,1e-4\na,60,0.6,40,2e-4\nb,0,0.8,40,1.3e-4\nb,60,0.8,40,2.6e-4\n";
    std::ofstream(dir / "base.yaml") << kFixturePipeline;
  };
  const std::string d0 = "name: d\ndiscrepancy:\n";
  c.push_back({"discrepancy_missing_base", "discrepancy", validate(), d0 + "  measured: m.csv\n  calibrate_on: [a]\n",
               "measured:", {"discrepancy.base is missing"}, discrepancy_files});
  c.push_back({"discrepancy_measured_unreadable", "discrepancy", validate(),
               d0 + "  measured: nothing.csv\n  base: base.yaml\n  calibrate_on: [a]\n", "nothing.csv",
               {"discrepancy.measured", "cannot read"}, discrepancy_files});
  c.push_back({"discrepancy_unknown_curve", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: base.yaml\n  calibrate_on: [a, c]\n", "calibrate_on",
               {"'c' is not a curve", "a, b"}, discrepancy_files});
  c.push_back({"discrepancy_nothing_held_out", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: base.yaml\n  calibrate_on: [a, b]\n", "calibrate_on",
               {"leave at least one out"}, discrepancy_files});
  c.push_back({"discrepancy_bad_iterations", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: base.yaml\n  calibrate_on: [a]\n  iterations: 0\n", "iterations",
               {"discrepancy.iterations", "[1, 20]"}, discrepancy_files});
  c.push_back({"discrepancy_with_stages", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: base.yaml\n  calibrate_on: [a]\n" + kFixtureStages, "- plugin: fixture_source",
               {"no 'stages' of its own"}, discrepancy_files});
  c.push_back({"discrepancy_with_sweep", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: base.yaml\n  calibrate_on: [a]\nsweep:\n  settings.seed: [1, 2]\n",
               "settings.seed", {"cannot have a sweep"}, discrepancy_files});
  c.push_back({"discrepancy_base_invalid", "discrepancy", validate(),
               d0 + "  measured: m.csv\n  base: m.csv\n  calibrate_on: [a]\n", "base:",
               {"discrepancy.base"}, discrepancy_files});
  return c;
}

// ---- the checks -----------------------------------------------------------------------------------------------

// The 1-based line of the first line of `text` containing `needle` (0 when none).
int line_of(const std::string& text, const std::string& needle) {
  const size_t at = text.find(needle);
  if (at == std::string::npos) return 0;
  return 1 + int(std::count(text.begin(), text.begin() + long(at), '\n'));
}

// Whether `message` holds "<file>:<digit>".
bool names_some_line(const std::string& message, const std::string& file) {
  for (size_t at = message.find(file + ":"); at != std::string::npos; at = message.find(file + ":", at + 1)) {
    const size_t next = at + file.size() + 1;
    if (next < message.size() && std::isdigit(static_cast<unsigned char>(message[next]))) return true;
  }
  return false;
}

// Everything wrong with the outcome of `c` (empty: it keeps the contract).
std::vector<std::string> problems_of(const BadInput& c, const Outcome& o, const fs::path& dir, const fs::path& file) {
  std::vector<std::string> p;
  auto need = [&](bool ok, const std::string& what) {
    if (!ok) p.push_back(what);
  };
  need(!o.signaled, "killed by signal " + std::to_string(o.signal));
  const auto err_lines = nonempty_lines(o.err);
  std::string message;  // what the fragments are looked for in
  if (c.outcome == Expect::kWarning) {
    need(o.exit_code == 0, "the listing exits with " + std::to_string(o.exit_code) + ", expected 0 (warn, continue)");
    need(contains(o.out, "fixture_sink"), "the listing stops: the fixture plugins are not listed");
    for (const auto& l : err_lines) need(l.rfind("warning: ", 0) == 0, "stderr line that is not a warning: " + l);
    message = o.err;
  } else if (c.outcome == Expect::kUsage) {
    need(o.exit_code != 0 && o.exit_code != -1, "exit code " + std::to_string(o.exit_code) + ", expected non-zero");
    message = o.err;
  } else {
    need(o.exit_code == 2, "exit code " + std::to_string(o.exit_code) + ", expected 2 (creepdem::Error)");
    need(err_lines.size() == 1, std::to_string(err_lines.size()) + " lines on stderr, expected exactly one");
    message = err_lines.empty() ? "" : err_lines.front();
    need(message.rfind("creepdem: error: ", 0) == 0, "stderr does not start with 'creepdem: error: '");
    if (!c.yaml.empty()) need(contains(message, file.string()), "the message does not name the file");
  }
  if (c.line_of == "*") {
    need(names_some_line(message, file.string()), "the message names no line");
  } else if (!c.line_of.empty()) {
    const int n = line_of(c.yaml, c.line_of);
    need(n > 0, "bad case: '" + c.line_of + "' is not in its own yaml");
    need(contains(message, file.string() + ":" + std::to_string(n)), "the message does not name line " + std::to_string(n));
  }
  for (const auto& f : c.expect) {
    const std::string want = replace_all(f, "{dir}", dir.string());
    need(contains(message, want), "the message lacks \"" + want + "\"");
  }
  // After a failed run: no result files in the output folder (nor in a failed sweep member's folder).
  if (c.outcome == Expect::kError)
    for (const auto& folder : c.result_free)
      for (const char* result : {"summary.json", "curves.csv", "results.h5", "sweep_summary.json"})
        need(!fs::exists(dir / folder / result), "a failed run left a result: " + (dir / folder / result).string());
  return p;
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_bad_input_is_refused_clearly) {
  const auto cases = catalogue();
  std::map<std::string, int> per_kind;
  std::vector<std::string> ids;
  int asserted = 0, known = 0, known_now_passing = 0;
  for (const auto& c : cases) {
    BOOST_TEST_REQUIRE(std::count(ids.begin(), ids.end(), c.id) == 0, "duplicate case id " << c.id);
    ids.push_back(c.id);
    ++per_kind[c.kind];
    const fs::path dir = scratch() / c.id;
    fs::create_directories(dir);
    const fs::path file = dir / (c.id + ".yaml");
    if (!c.yaml.empty()) std::ofstream(file) << c.yaml;
    if (c.setup) c.setup(dir);
    std::vector<std::string> args;
    std::string command = "creepdem";
    for (const auto& a : c.args) {
      args.push_back(replace_all(replace_all(replace_all(a, "{file}", file.string()), "{dir}", dir.string()),
                                 "{fixtures}", kFixtures));
      command += " " + args.back();
    }
    const Outcome o = run_creepdem(args, dir);
    const auto problems = problems_of(c, o, dir, file);
    std::string listed;
    for (const auto& p : problems) listed += "\n  - " + p;
    BOOST_TEST_CONTEXT("bad input '" << c.id << "' (" << c.kind << "): " << command << "\n  exit " << o.exit_code
                                     << (o.signaled ? " (signal)" : "") << ", stderr: " << o.err) {
      if (c.known_bug.empty()) {
        ++asserted;
        BOOST_TEST(problems.empty(), "contract broken:" << listed);
      } else {
        ++known;
        known_now_passing += problems.empty();
        BOOST_TEST_MESSAGE("KNOWN BUG " << c.id << ": " << c.known_bug
                                        << (problems.empty() ? "\n  (passes now: remove the known_bug mark)" : listed));
      }
    }
  }
  std::string kinds;
  for (const auto& [k, n] : per_kind) kinds += "\n  " + k + ": " + std::to_string(n);
  BOOST_TEST_MESSAGE("bad inputs: " << cases.size() << " (" << asserted << " asserted, " << known
                                    << " known bugs reported only, " << known_now_passing
                                    << " of those passing now)" << kinds);
  std::cout << "bad inputs: " << cases.size() << " (" << asserted << " asserted, " << known << " known bugs)\n";
  BOOST_TEST(cases.size() >= 60u);  // the catalogue must not silently shrink
  // The cases' folders are kept when something failed (to look at what the runs left), removed otherwise: every
  // passing run used to leave one in the temporary directory.
  const auto& results = boost::unit_test::results_collector.results(
      boost::unit_test::framework::current_test_case().p_id);
  if (results.passed()) fs::remove_all(scratch());
}
