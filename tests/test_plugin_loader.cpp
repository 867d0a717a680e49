// The plugin loader refuses bad libraries and bad parameters with messages that say what and where;
// the registry and the `creepdem plugins` command find plugins in the default and the extra folders.
// The bad libraries are built by tests/test_plugins/CMakeLists.txt into CREEPDEM_TEST_PLUGIN_DIR.
#define BOOST_TEST_MODULE plugin_loader
#define BOOST_BIND_GLOBAL_PLACEHOLDERS  // property_tree still includes the old boost/bind.hpp
#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <set>
#include <sstream>
#include <string>
#include <sys/wait.h>

using namespace creepdem;

namespace {

const std::string kTestDir = CREEPDEM_TEST_PLUGIN_DIR;
const std::string kLinear = CREEPDEM_PLUGIN_DIR "/libcreepdem_linear.so";
const std::string kCli = CREEPDEM_BINARY_DIR "/bin/creepdem";
const std::string kEngineAbi = fmt::format("{}.{}", CREEPDEM_ABI_MAJOR, CREEPDEM_ABI_MINOR);
const char* const kBadDefects[] = {"wrong_major", "missing_entry", "small_struct", "newer_minor", "null_compute"};

std::string bad_lib(const std::string& defect) { return kTestDir + "/libcreepdem_bad_" + defect + ".so"; }

// The message of the creepdem::Error that f throws ("" when it throws nothing).
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// A macro so a failure reports the caller's line; the message is evaluated once.
#define CHECK_MENTIONS(message, part)                                                      \
  do {                                                                                     \
    const std::string msg_ = (message), part_ = (part);                                   \
    BOOST_TEST(contains(msg_, part_), "message '" << msg_ << "' should mention '" << part_ << "'"); \
  } while (0)

std::string load_error(const std::string& defect) {
  const std::string msg = error_of([&] { load_plugin_file(bad_lib(defect)); });
  BOOST_TEST_MESSAGE(defect << ": " << msg);
  BOOST_TEST(!msg.empty(), defect << " was accepted");
  CHECK_MENTIONS(msg, bad_lib(defect));  // always the file
  return msg;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
// Libraries. ABI refusals name the file, the entry-point symbol and both ABI versions.

BOOST_AUTO_TEST_CASE(wrong_abi_major_is_refused) {
  const std::string msg = load_error("wrong_major");
  CHECK_MENTIONS(msg, CREEPDEM_PLUGIN_ENTRY_SYMBOL);
  CHECK_MENTIONS(msg, fmt::format("{}.{}", CREEPDEM_ABI_MAJOR + 1, CREEPDEM_ABI_MINOR));  // the plugin's
  CHECK_MENTIONS(msg, kEngineAbi);                                                       // the engine's
}

BOOST_AUTO_TEST_CASE(newer_abi_minor_is_refused) {
  const std::string msg = load_error("newer_minor");
  CHECK_MENTIONS(msg, CREEPDEM_PLUGIN_ENTRY_SYMBOL);
  CHECK_MENTIONS(msg, fmt::format("{}.{}", CREEPDEM_ABI_MAJOR, CREEPDEM_ABI_MINOR + 1));
  CHECK_MENTIONS(msg, kEngineAbi);
}

BOOST_AUTO_TEST_CASE(too_small_info_struct_is_refused) {
  const std::string msg = load_error("small_struct");
  CHECK_MENTIONS(msg, CREEPDEM_PLUGIN_ENTRY_SYMBOL);
  CHECK_MENTIONS(msg, std::to_string(offsetof(creepdem_plugin_info, contact)));  // its size
  CHECK_MENTIONS(msg, std::to_string(sizeof(creepdem_plugin_info)));            // the size needed
  CHECK_MENTIONS(msg, kEngineAbi);
}

BOOST_AUTO_TEST_CASE(missing_entry_point_is_refused) {
  const std::string msg = load_error("missing_entry");
  CHECK_MENTIONS(msg, std::string("'") + CREEPDEM_PLUGIN_ENTRY_SYMBOL + "'");
}

BOOST_AUTO_TEST_CASE(null_compute_is_refused) {
  const std::string msg = load_error("null_compute");
  CHECK_MENTIONS(msg, "bad_null_compute");  // the plugin's name
  CHECK_MENTIONS(msg, "compute");
}

BOOST_AUTO_TEST_CASE(missing_file_is_refused) {
  const std::string file = kTestDir + "/libcreepdem_no_such_plugin.so";
  const std::string msg = error_of([&] { load_plugin_file(file); });
  CHECK_MENTIONS(msg, file);
}

BOOST_AUTO_TEST_CASE(good_libraries_load) {
  const auto linear = load_plugin_file(kLinear);
  BOOST_TEST(linear.name() == "linear");
  BOOST_TEST(linear.is_contact());
  BOOST_TEST(linear.history_size() == 4);  // a tangent vector and a scalar
  const auto extra = load_plugin_file(kTestDir + "/libcreepdem_test_extra.so");
  BOOST_TEST(extra.name() == "test_extra");
  BOOST_TEST(extra.info().param_count == 1);
}

// A folder with good and bad libraries: the good ones are listed, each bad one is a problem (naming its
// file), and the scan does not stop at the first bad one.
BOOST_AUTO_TEST_CASE(registry_lists_good_and_reports_bad) {
  const PluginRegistry reg({CREEPDEM_PLUGIN_DIR, kTestDir});
  BOOST_TEST(reg.find("linear") != nullptr);
  BOOST_TEST(reg.find("test_extra") != nullptr);
  for (const char* defect : kBadDefects) {
    BOOST_TEST(reg.find(std::string("bad_") + defect) == nullptr, defect << " was listed");
    int mentions = 0;
    for (const auto& p : reg.problems()) mentions += contains(p, bad_lib(defect));
    BOOST_TEST(mentions == 1, defect << " is reported " << mentions << " times");
  }
  BOOST_TEST(&reg.get("test_extra", CREEPDEM_KIND_CONTACT) == reg.find("test_extra"));
  const std::string msg = error_of([&] { reg.get("linaer", CREEPDEM_KIND_CONTACT); });
  CHECK_MENTIONS(msg, "'linaer'");
  CHECK_MENTIONS(msg, "did you mean 'linear'");
  CHECK_MENTIONS(error_of([&] { reg.get("linear", CREEPDEM_KIND_STAGE); }), "not a stage plugin");
}

// ---------------------------------------------------------------------------------------------------
// Parameters of the real `linear` plugin. Every refusal names the key, the plugin and where.

namespace {
const std::string kWhere = "pipeline.yaml:12: stage 'loading'";
ParamValue number(double v) { return {v, {}}; }
ParamValue text(const std::string& s) { return {{}, s}; }

std::string param_error(const ParamMap& given) {
  static const auto linear = load_plugin_file(kLinear);
  const std::string msg = error_of([&] { resolve_params(linear.info(), given, kWhere); });
  BOOST_TEST_MESSAGE(msg);
  BOOST_TEST(!msg.empty(), "parameters were accepted");
  CHECK_MENTIONS(msg, kWhere);
  CHECK_MENTIONS(msg, "'linear'");
  return msg;
}
}  // namespace

BOOST_AUTO_TEST_CASE(valid_parameters_resolve_with_defaults) {
  const auto linear = load_plugin_file(kLinear);
  const auto r = resolve_params(linear.info(), {{"k_n", number(2e5)}, {"friction", number(0.3)}}, kWhere);
  BOOST_TEST(r.numbers.size() == size_t(linear.info().param_count));
  BOOST_TEST(r.numbers[param_index(linear.info(), "k_n")] == 2e5);
  BOOST_TEST(r.numbers[param_index(linear.info(), "friction")] == 0.3);
  const int ld = param_index(linear.info(), "limit_damping");
  BOOST_TEST(r.numbers[ld] == linear.info().params[ld].default_value);  // absent: the default
}

BOOST_AUTO_TEST_CASE(unknown_key_suggests_nearest) {
  const std::string msg = param_error({{"k_n", number(1e5)}, {"frictoin", number(0.3)}});
  CHECK_MENTIONS(msg, "'frictoin'");
  CHECK_MENTIONS(msg, "did you mean 'friction'");
  const std::string msg2 = param_error({{"kn", number(1e5)}});
  CHECK_MENTIONS(msg2, "'kn'");
  CHECK_MENTIONS(msg2, "did you mean 'k_n'");
}

BOOST_AUTO_TEST_CASE(missing_required_value_is_refused) {
  const std::string msg = param_error({{"friction", number(0.3)}});
  CHECK_MENTIONS(msg, "missing");
  CHECK_MENTIONS(msg, "'k_n'");
}

BOOST_AUTO_TEST_CASE(out_of_range_is_refused) {
  const std::string msg = param_error({{"k_n", number(1e5)}, {"friction", number(-0.1)}});
  CHECK_MENTIONS(msg, "'friction'");
  CHECK_MENTIONS(msg, "out of range [0, 1000]");
  CHECK_MENTIONS(param_error({{"k_n", number(1e16)}}), "'k_n'");  // above the maximum
}

BOOST_AUTO_TEST_CASE(non_finite_is_refused) {
  const std::string msg = param_error({{"k_n", number(std::nan(""))}});
  CHECK_MENTIONS(msg, "'k_n'");
  CHECK_MENTIONS(msg, "nan");
  CHECK_MENTIONS(param_error({{"k_n", number(std::numeric_limits<double>::infinity())}}), "'k_n'");
}

BOOST_AUTO_TEST_CASE(text_for_a_number_is_refused) {
  const std::string msg = param_error({{"k_n", text("stiff")}});
  CHECK_MENTIONS(msg, "'k_n'");
  CHECK_MENTIONS(msg, "must be a number");
  CHECK_MENTIONS(msg, "'stiff'");
}

BOOST_AUTO_TEST_CASE(cross_parameter_check_is_applied) {
  // limit_damping is in range [0, 1] but the law accepts only 0 or 1 (its check_params).
  const std::string msg = param_error({{"k_n", number(1e5)}, {"limit_damping", number(0.5)}});
  CHECK_MENTIONS(msg, "limit_damping");
}

// ---------------------------------------------------------------------------------------------------
// The command line: `creepdem plugins --json`, extra folders from --plugin-path and CREEPDEM_PLUGIN_PATH.

namespace {
struct CliResult {
  int status = -1;
  std::string out;
};

// Runs the CLI through the shell with `env` prepended (e.g. "CREEPDEM_PLUGIN_PATH=dir"), stdout only.
CliResult run_cli(const std::string& args, const std::string& env = "") {
  const std::string cmd = fmt::format("env -u CREEPDEM_PLUGIN_PATH {} '{}' {} 2>/dev/null", env, kCli, args);
  CliResult r;
  FILE* pipe = popen(cmd.c_str(), "r");
  BOOST_TEST_REQUIRE(pipe != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
  const int raw = pclose(pipe);
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return r;
}

// Parses the JSON listing (throws, failing the test, when it is not valid JSON).
boost::property_tree::ptree parse_listing(const CliResult& r) {
  BOOST_TEST_REQUIRE(r.status == 0);
  std::istringstream in(r.out);
  boost::property_tree::ptree tree;
  try {
    boost::property_tree::read_json(in, tree);
  } catch (const boost::property_tree::json_parser_error& e) {
    BOOST_FAIL("invalid JSON from creepdem plugins --json: " << e.what() << "\n" << r.out);
  }
  return tree;
}

std::set<std::string> listed_names(const boost::property_tree::ptree& tree) {
  std::set<std::string> names;
  for (const auto& p : tree.get_child("plugins")) names.insert(p.second.get<std::string>("name"));
  return names;
}

size_t problems_naming(const boost::property_tree::ptree& tree, const std::string& file) {
  size_t n = 0;
  for (const auto& p : tree.get_child("problems")) n += contains(p.second.data(), file);
  return n;
}
}  // namespace

BOOST_AUTO_TEST_CASE(cli_json_lists_linear_with_parameters) {
  const auto tree = parse_listing(run_cli("plugins --json"));
  const boost::property_tree::ptree* linear = nullptr;
  for (const auto& p : tree.get_child("plugins"))
    if (p.second.get<std::string>("name") == "linear") linear = &p.second;
  BOOST_TEST_REQUIRE(linear != nullptr);
  BOOST_TEST(linear->get<std::string>("kind") == "contact");
  BOOST_TEST(linear->get<std::string>("abi") == kEngineAbi);
  std::set<std::string> params;
  for (const auto& q : linear->get_child("parameters")) {
    const auto& s = q.second;
    const std::string name = s.get<std::string>("name");
    params.insert(name);
    if (name == "k_n") {
      BOOST_TEST(s.get<std::string>("unit") == "N/m");
      BOOST_TEST(s.get<std::string>("required") == "true");
    }
    if (name == "friction") BOOST_TEST(s.get<double>("default") == 0.5);
  }
  const auto linear_plugin = load_plugin_file(kLinear);
  BOOST_TEST(params.size() == size_t(linear_plugin.info().param_count));
  for (int k = 0; k < linear_plugin.info().param_count; ++k)
    BOOST_TEST(params.count(linear_plugin.info().params[k].name) == 1u);
  // The extra test folder is not searched by default.
  BOOST_TEST(listed_names(tree).count("test_extra") == 0u);
}

BOOST_AUTO_TEST_CASE(cli_plugin_path_option_adds_a_folder) {
  // Before and after the subcommand: `creepdem --plugin-path DIR plugins`, `creepdem plugins --plugin-path DIR`.
  for (const std::string& args : {fmt::format("--plugin-path '{}' plugins --json", kTestDir),
                                 fmt::format("plugins --json --plugin-path '{}'", kTestDir)}) {
    BOOST_TEST_CONTEXT(args) {
      const auto tree = parse_listing(run_cli(args));
      const auto names = listed_names(tree);
      BOOST_TEST(names.count("test_extra") == 1u);
      BOOST_TEST(names.count("linear") == 1u);
      for (const char* defect : kBadDefects) BOOST_TEST(problems_naming(tree, bad_lib(defect)) == 1u, defect);
    }
  }
}

BOOST_AUTO_TEST_CASE(cli_environment_adds_folders) {
  // ':'-separated; an empty or missing entry is skipped.
  const auto tree =
      parse_listing(run_cli("plugins --json", fmt::format("CREEPDEM_PLUGIN_PATH='/nonexistent::{}'", kTestDir)));
  BOOST_TEST(listed_names(tree).count("test_extra") == 1u);
  BOOST_TEST(problems_naming(tree, bad_lib("wrong_major")) == 1u);
  // Text output names the plugin too.
  const auto text_out = run_cli("plugins", fmt::format("CREEPDEM_PLUGIN_PATH='{}'", kTestDir));
  BOOST_TEST(text_out.status == 0);
  BOOST_TEST(contains(text_out.out, "test_extra"));
}
