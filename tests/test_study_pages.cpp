// One study of pipelines/ at quick fidelity, end to end through the real CLI (one thread, so that two studies run
// side by side under ctest -j2), and what its report page promises, read from the study's own `report:` section:
// every figure drawn by gnuplot (the PNG exists, is a PNG, and the page shows it), every number of the paper
// beside ours, and a verdict (AGREES / DISAGREES) for every trend the paper states.
// CTest runs it once per study: `test_study_pages -- STUDY` (tests/CMakeLists.txt).
#define BOOST_TEST_MODULE study_pages
#include <boost/test/unit_test.hpp>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::slurp;

std::string study_name() {
  const auto& suite = boost::unit_test::framework::master_test_suite();
  BOOST_REQUIRE_MESSAGE(suite.argc >= 2, "usage: test_study_pages -- STUDY (a pipeline name in pipelines/)");
  return suite.argv[suite.argc - 1];
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}
}  // namespace

BOOST_AUTO_TEST_CASE(study_runs_at_quick_fidelity_and_its_page_has_its_figures_tables_and_verdicts) {
  const std::string study = study_name();
  const fs::path pipeline = fs::path(CREEPDEM_SOURCE_DIR) / "pipelines" / (study + ".yaml");
  BOOST_REQUIRE_MESSAGE(fs::exists(pipeline), pipeline << " does not exist");
  const fs::path out = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / ("study_" + study);
  fs::remove_all(out);
  fs::create_directories(out.parent_path());
  const std::string log = out.string() + ".log";
  const std::string cmd = "cd " CREEPDEM_SOURCE_DIR " && " CREEPDEM_BINARY_DIR "/bin/creepdem run pipelines/" + study +
                          ".yaml --fidelity quick --threads 1 --quiet --no-snapshots --out " + out.string() + " > " +
                          log + " 2>&1";
  const int rc = std::system(cmd.c_str());
  BOOST_REQUIRE_MESSAGE(rc == 0, study << " failed; see " << log << ":\n" << slurp(log));
  // A study writes summary.json, a sweep sweep_summary.json (and a summary.json per member).
  const fs::path summary = fs::exists(out / "summary.json") ? out / "summary.json" : out / "sweep_summary.json";
  BOOST_REQUIRE_MESSAGE(fs::exists(summary), "neither summary.json nor sweep_summary.json in " << out);
  BOOST_TEST(!nlohmann::json::parse(slurp(summary)).empty());

  const fs::path page_path = out / "report" / (study + ".html");
  BOOST_REQUIRE_MESSAGE(fs::exists(page_path), page_path << " was not written");
  const std::string page = slurp(page_path);
  BOOST_TEST(slurp(out / "report" / "index.html").find(study + ".html") != std::string::npos);

  const YAML::Node report = YAML::LoadFile(pipeline.string())["report"];
  BOOST_REQUIRE_MESSAGE(report && report.IsMap(), pipeline << " has no report: section");
  size_t figures = 0;
  for (const auto& f : report["figures"]) {
    const std::string png = "figures/" + study + "_" + f["id"].as<std::string>() + ".png";
    BOOST_TEST_CONTEXT("figure " << png) {
      BOOST_TEST(page.find("src=\"" + png + "\"") != std::string::npos);
      const std::string bytes = slurp(out / "report" / png);
      BOOST_TEST(bytes.size() > 1000u);                   // a drawn plot, not an empty file
      BOOST_TEST(bytes.rfind("\x89PNG", 0) == 0u);         // written by gnuplot's PNG terminal
    }
    ++figures;
  }
  const YAML::Node compare = report["compare"] ? report["compare"] : YAML::Node(YAML::NodeType::Sequence);
  for (const auto& c : compare) {
    BOOST_TEST_CONTEXT("paper number " << c["label"].as<std::string>()) {
      BOOST_TEST(page.find(c["label"].as<std::string>()) != std::string::npos);
    }
  }
  const size_t trends = report["trends"] ? report["trends"].size() : 0;
  BOOST_TEST(count(page, "AGREES") >= trends);  // "DISAGREES" contains "AGREES": either verdict counts once
  BOOST_TEST_MESSAGE(study << ": " << figures << " figures, " << compare.size() << " paper numbers, "
                           << trends << " trends on the page");
  BOOST_TEST(figures + compare.size() + trends > 0u);  // a page with nothing of the paper's is a bug
}
