// A prepared specimen kept in a file (--save-specimen) and a run started from it (--specimen): the run skips the
// stages the file stands for and gives the results of the run that prepared it; the file's record of its
// preparation must be this run's, except for the build that made it (a specimen kept fixed while the code
// changes); a sweep's members take it alike; and every misuse is refused with an error naming the file and what
// is wrong.
#define BOOST_TEST_MODULE prepared_specimen
#include <boost/test/unit_test.hpp>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "test_files.hpp"

namespace fs = std::filesystem;

namespace {
using test_files::results_without_timings;
using test_files::slurp;
const fs::path kDir = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "prepared_specimen";

const std::string kPipeline = std::string("name: prepared_small\nsettings: {seed: 5, temperature_c: 40}\n") +
                              test_files::kSmallSpecimenStages + R"(  - plugin: loading
    params: {stress: 0.6 MPa, duration: 600 s, ramp_time: 10 s, dt: 10 s}
  - plugin: postprocess
)";

// Runs `pipeline` (in kDir) into `out` with `extra` options: the exit code; the console output in <out>.log.
int run(const std::string& pipeline, const fs::path& out, const std::string& extra) {
  const std::string cmd = std::string(CREEPDEM_BINARY_DIR "/bin/creepdem run ") + (kDir / pipeline).string() +
                          " --out " + out.string() + " --quiet --no-snapshots --no-report --threads 1 " + extra +
                          " > " + (out.string() + ".log") + " 2>&1";
  return std::system(cmd.c_str());
}
std::string console(const fs::path& out) { return slurp(out.string() + ".log"); }

// How many stages of a run its summary says came from a prepared specimen file.
size_t stages_from_specimen(const fs::path& run_dir) {
  size_t n = 0;
  const auto summary = nlohmann::json::parse(slurp(run_dir / "summary.json"));
  for (const auto& st : summary["stages"]) n += st.contains("from_specimen") ? 1 : 0;
  return n;
}

// Rewrites the 'pipeline' record of a checkpoint file (HDF5 attribute) through `edit`.
void edit_record(const fs::path& file, const std::function<std::string(std::string)>& edit) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  BOOST_REQUIRE(f >= 0);
  const hid_t a = H5Aopen(f, "pipeline", H5P_DEFAULT);
  const hid_t type = H5Aget_type(a);
  std::string s(H5Tget_size(type), '\0');
  H5Aread(a, type, s.data());
  H5Tclose(type), H5Aclose(a);
  while (!s.empty() && s.back() == '\0') s.pop_back();
  const std::string edited = edit(s);
  H5Adelete(f, "pipeline");
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, edited.size() + 1);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t b = H5Acreate2(f, "pipeline", t, space, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(b, t, edited.c_str());
  H5Aclose(b), H5Sclose(space), H5Tclose(t), H5Fclose(f);
}

struct Prepared {
  Prepared() {
    fs::remove_all(kDir);
    fs::create_directories(kDir);
    std::ofstream(kDir / "p.yaml") << kPipeline;
    std::ofstream(kDir / "sweep.yaml") << kPipeline << "sweep:\n  stages.loading.stress: [0.4 MPa, 0.8 MPa]\n";
    BOOST_REQUIRE_EQUAL(run("p.yaml", kDir / "saved", "--save-specimen " + specimen.string()), 0);
  }
  fs::path specimen = kDir / "specimen.h5";
};
}  // namespace

BOOST_FIXTURE_TEST_SUITE(prepared_specimen, Prepared)

BOOST_AUTO_TEST_CASE(a_run_from_the_saved_specimen_gives_the_same_results) {
  BOOST_REQUIRE(fs::exists(specimen));
  BOOST_TEST(!fs::exists(specimen.string() + ".tmp"));  // written whole, then renamed into place
  BOOST_TEST(slurp(kDir / "saved" / "log.txt").find("prepared specimen written to") != std::string::npos);
  const fs::path from = kDir / "from_specimen";
  BOOST_REQUIRE_EQUAL(run("p.yaml", from, "--specimen " + specimen.string()), 0);
  BOOST_TEST(slurp(from / "curves.csv") == slurp(kDir / "saved" / "curves.csv"));
  BOOST_TEST(results_without_timings(from) == results_without_timings(kDir / "saved"));
  BOOST_TEST(stages_from_specimen(from) == 4u);  // gradation, clumps, mortar_fill, contact_assignment
  BOOST_TEST(stages_from_specimen(kDir / "saved") == 0u);
  const std::string log = slurp(from / "log.txt");
  BOOST_TEST(log.find("taken from the prepared specimen") != std::string::npos);
  BOOST_TEST(log.find("stage mortar_fill (") == std::string::npos);  // not run
  // The loading's parameters are this run's own: another stress from the same specimen gives another curve.
  const fs::path other = kDir / "other_stress";
  BOOST_REQUIRE_EQUAL(run("p.yaml", other, "--specimen " + specimen.string() + " --set stages.loading.stress=0.8MPa"),
                      0);
  BOOST_TEST(stages_from_specimen(other) == 4u);
  BOOST_TEST(slurp(other / "curves.csv") != slurp(from / "curves.csv"));
}

BOOST_AUTO_TEST_CASE(a_specimen_of_another_build_serves_and_says_so) {
  edit_record(specimen, [](std::string key) {
    const size_t at = key.rfind("creepdem_commit: ");
    BOOST_REQUIRE(at != std::string::npos);
    return key.substr(0, at) + "creepdem_commit: 0123456789abcdef\n";
  });
  const fs::path from = kDir / "other_build";
  BOOST_REQUIRE_EQUAL(run("p.yaml", from, "--specimen " + specimen.string()), 0);
  BOOST_TEST(slurp(from / "log.txt").find("built by creepdem 0123456789abcdef, this is") != std::string::npos);
  BOOST_TEST(slurp(from / "curves.csv") == slurp(kDir / "saved" / "curves.csv"));
}

BOOST_AUTO_TEST_CASE(a_specimen_of_another_preparation_is_refused) {
  const fs::path out = kDir / "other_seed";
  BOOST_TEST(run("p.yaml", out, "--specimen " + specimen.string() + " --seed 6") != 0);
  const std::string text = console(out);
  BOOST_TEST_MESSAGE(text);
  BOOST_TEST(text.find(specimen.string()) != std::string::npos);
  BOOST_TEST(text.find("prepared with other settings or stages") != std::string::npos);
  BOOST_TEST(text.find("seed: 5") != std::string::npos);  // the line that differs, from both records
  BOOST_TEST(text.find("seed: 6") != std::string::npos);
  BOOST_TEST(!fs::exists(out / "curves.csv"));
}

BOOST_AUTO_TEST_CASE(misuse_is_refused_with_the_reason) {
  const fs::path not_hdf5 = kDir / "not_a_specimen.h5";
  std::ofstream(not_hdf5) << "plain text\n";
  BOOST_TEST(run("p.yaml", kDir / "bad_file", "--specimen " + not_hdf5.string()) != 0);
  BOOST_TEST(console(kDir / "bad_file").find(not_hdf5.string() + ": cannot open the checkpoint") != std::string::npos);

  BOOST_TEST(run("p.yaml", kDir / "missing", "--specimen " + (kDir / "nowhere.h5").string()) != 0);
  BOOST_TEST(console(kDir / "missing").find("nowhere.h5") != std::string::npos);

  BOOST_TEST(run("p.yaml", kDir / "no_folder", "--save-specimen " + (kDir / "nowhere" / "s.h5").string()) != 0);
  BOOST_TEST(console(kDir / "no_folder").find("no folder") != std::string::npos);
  // refused before the preparation runs
  BOOST_TEST((slurp(kDir / "no_folder" / "log.txt").find("stage mortar_fill (") == std::string::npos));

  BOOST_TEST(run("sweep.yaml", kDir / "sweep_save", "--save-specimen " + (kDir / "s.h5").string()) != 0);
  BOOST_TEST(console(kDir / "sweep_save").find("--save-specimen serves a single run") != std::string::npos);
  BOOST_TEST(!fs::exists(kDir / "s.h5"));
}

BOOST_AUTO_TEST_CASE(a_sweep_takes_the_specimen_in_every_member) {
  // A sweep over the load from one prepared specimen, one member after the other and two at a time (worker
  // processes): each member takes its preparation from the file, and the curves are those of the sweep that
  // prepares its own specimen.
  const fs::path own = kDir / "sweep_own", serial = kDir / "sweep_serial", parallel = kDir / "sweep_parallel";
  BOOST_REQUIRE_EQUAL(run("sweep.yaml", own, ""), 0);
  BOOST_REQUIRE_EQUAL(run("sweep.yaml", serial, "--specimen " + specimen.string()), 0);
  BOOST_REQUIRE_EQUAL(run("sweep.yaml", parallel, "--specimen " + specimen.string() + " --jobs 2"), 0);
  for (const fs::path& out : {serial, parallel}) {
    BOOST_TEST_CONTEXT(out.filename().string()) {
      BOOST_TEST(slurp(out / "curves.csv") == slurp(own / "curves.csv"));
      size_t members = 0;
      for (const auto& e : fs::directory_iterator(out)) {
        if (!e.is_directory()) continue;
        BOOST_TEST(stages_from_specimen(e.path()) == 4u);
        ++members;
      }
      BOOST_TEST(members == 2u);
      BOOST_TEST(!fs::exists(out / "specimen_cache"));
    }
  }
  // A sweep whose members prepare differently: the member of the other seed is refused, naming the line.
  std::ofstream(kDir / "seeds.yaml") << kPipeline << "sweep:\n  settings.seed: [5, 6]\n";
  BOOST_TEST(run("seeds.yaml", kDir / "sweep_seeds", "--specimen " + specimen.string()) != 0);
  BOOST_TEST(console(kDir / "sweep_seeds").find("seed: 6") != std::string::npos);
}

BOOST_AUTO_TEST_SUITE_END()
