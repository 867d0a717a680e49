// Replays every input the fuzzers found (tests/fuzz/regressions/<harness>/) through the same checks the
// harnesses make (tests/fuzz/fuzz_targets.hpp), in the normal build: each input must load or be refused with
// creepdem::Error, and accepted curve files must keep curves.hpp's promises and survive a write/read round
// trip. Files named known_* are findings not fixed yet: they are replayed and reported, not asserted; rename
// one (drop "known_") once its fix lands, and from then on it guards against the bug coming back.
#define BOOST_TEST_MODULE fuzz_regressions
#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <fstream>
#include <iterator>

#include "fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {

const fs::path kFuzzDir = fs::path(CREEPDEM_SOURCE_DIR) / "tests" / "fuzz";

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file() && e.path().filename().string()[0] != '.') files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}
std::vector<fs::path> inputs(const std::string& harness) { return files_in(kFuzzDir / "regressions" / harness); }

std::vector<uint8_t> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The finding `check` reports for `file` ("" when the input keeps the contract).
std::string finding(void (*check)(const uint8_t*, size_t), const fs::path& file) {
  const auto data = bytes(file);
  try {
    check(data.data(), data.size());
  } catch (const std::exception& e) {
    return std::string("escaped exception: ") + e.what();
  } catch (...) {
    return "escaped a non-standard exception";
  }
  return "";
}

// Replays all inputs of one harness; returns how many were asserted.
size_t replay(const std::string& harness, void (*check)(const uint8_t*, size_t)) {
  size_t asserted = 0;
  for (const auto& f : inputs(harness)) {
    const std::string name = f.filename().string();
    const std::string what = finding(check, f);
    if (name.rfind("known_", 0) == 0) {
      BOOST_TEST_MESSAGE("open finding " << harness << "/" << name << ": "
                                         << (what.empty() ? "passes now: drop the known_ prefix" : what));
      continue;
    }
    ++asserted;
    BOOST_TEST(what.empty(), harness << "/" << name << ": " << what);
  }
  return asserted;
}

}  // namespace

BOOST_AUTO_TEST_CASE(pipeline_reader_regressions) {
  BOOST_REQUIRE(creepdem::fuzz::fuzz_registry().find("fixture_source"));  // else nothing gets past the registry
  const size_t n = replay("pipeline", creepdem::fuzz::check_pipeline_input);
  BOOST_TEST_MESSAGE(n << " pipeline regression inputs asserted");
  BOOST_TEST(inputs("pipeline").size() > 0u);
}

BOOST_AUTO_TEST_CASE(curve_reader_regressions) {
  const size_t n = replay("curves", creepdem::fuzz::check_curves_input);
  BOOST_TEST_MESSAGE(n << " curve regression inputs asserted");
  BOOST_TEST(inputs("curves").size() > 0u);
}

// The seeds must keep their meaning: every seed not named bad_* loads (a seed refused at once would send the
// fuzzer exploring error paths only), and the bad_* ones are refused with creepdem::Error.
BOOST_AUTO_TEST_CASE(seed_corpora_are_valid) {
  const auto curves = files_in(kFuzzDir / "corpus_curves");
  BOOST_TEST(curves.size() >= 3u);
  for (const auto& f : curves) {
    BOOST_CHECK_NO_THROW(creepdem::read_curves(f));
    BOOST_TEST(finding(creepdem::fuzz::check_curves_input, f).empty(), f.filename());
  }
  const auto pipelines = files_in(kFuzzDir / "corpus_pipeline");
  BOOST_TEST(pipelines.size() >= 3u);
  for (const auto& f : pipelines) {
    BOOST_TEST_CONTEXT("seed " << f.filename()) {
      if (f.filename().string().rfind("bad_", 0) == 0)
        BOOST_CHECK_THROW(creepdem::load_pipeline(f, creepdem::fuzz::fuzz_registry()), creepdem::Error);
      else
        BOOST_CHECK_NO_THROW(creepdem::load_pipeline(f, creepdem::fuzz::fuzz_registry()));
    }
  }
}
