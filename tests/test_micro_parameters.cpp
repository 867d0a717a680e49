// The micro_parameters stage: Table 3 recomputed from Table 2 by Eq. 1 / Eq. 2 and audited entry by entry.
#define BOOST_TEST_MODULE micro_parameters
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "test_stage_run_helpers.hpp"

namespace fs = std::filesystem;
using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

const fs::path kData = fs::path(CREEPDEM_SOURCE_DIR) / "datasets";
const char* kEntries[] = {"k_mn", "c_mn", "k_kn", "c_kn", "k_ms", "c_ms", "k_ks", "c_ks"};

creepdem::ParamMap data_params(creepdem::ParamMap extra = {}) {
  extra.emplace("table2", txt((kData / "table2_burgers.csv").string()));  // keeps a value the test gave
  extra.emplace("table3", txt((kData / "table3_micro.csv").string()));
  return extra;
}

std::vector<std::vector<std::string>> read_rows(const fs::path& file) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f(1);
    for (char ch : line) {
      if (ch == ',') f.emplace_back();
      else f.back() += ch;
    }
    rows.push_back(f);
  }
  return rows;
}

}  // namespace

// All 16 printed entries are audited, each with a difference, and the CSV agrees with the results.
BOOST_AUTO_TEST_CASE(audits_all_sixteen_entries) {
  const auto out = test_stage::out_dir("micro_parameters_all");
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  test_stage::run(host, "micro_parameters", data_params());
  BOOST_TEST(result(host, "table3_entries") == 16.0);
  double reproduced = 0;
  for (const char* contact : {"mortar_mortar", "aggregate_mortar"})
    for (const char* e : kEntries) {
      const std::string key = std::string("table3_") + contact + "_" + e;
      BOOST_TEST_CONTEXT(key) {
        BOOST_TEST(std::isfinite(result(host, key + "_rel_diff")));
        const double flag = result(host, key + "_reproduced");
        BOOST_TEST((flag == 0.0 || flag == 1.0));
        // reproduced <=> |rel_diff| within the default 1 % tolerance
        BOOST_TEST(flag == (std::abs(result(host, key + "_rel_diff")) <= 0.01 ? 1.0 : 0.0));
        reproduced += flag;
      }
    }
  BOOST_TEST(result(host, "table3_reproduced_count") == reproduced);

  const auto rows = read_rows(out / "table3_audit.csv");
  BOOST_REQUIRE(rows.size() == 17u);  // header + 16
  const size_t ncol = rows[0].size();
  for (size_t r = 1; r < rows.size(); ++r) {
    BOOST_TEST(rows[r].size() == ncol, "row " << r << " has " << rows[r].size() << " fields");
    BOOST_TEST(!rows[r].back().empty(), "row " << r << " has no note");
  }
  BOOST_TEST(fs::exists(out / "table3_readings.csv"));
}

// Eq. 1 (mortar-mortar) and Eq. 2 (aggregate-mortar) at 40 C against a hand computation with Table 2's
// 40 C column, L = 1 mm, nu = 0.5 (Eq. 1), nu = 0.25 and E = 55 GPa, G = E/2.5 (Eq. 2).
BOOST_AUTO_TEST_CASE(equations_match_hand_computation_at_40C) {
  const auto out = test_stage::out_dir("micro_parameters_hand");
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  test_stage::run(host, "micro_parameters", data_params());
  const double E1 = 1105.924e6, E2 = 705.477e6, eta1 = 2.52e12, eta2 = 4.57e11, L = 1e-3;
  const double hand_mm[8] = {2 * E1 * L,   2 * eta1 * L,   2 * E2 * L,   2 * eta2 * L,
                             E1 * L / 1.5, eta1 * L / 1.5, E2 * L / 1.5, eta2 * L / 1.5};
  for (int k = 0; k < 8; ++k) {
    const std::string unit = kEntries[k][0] == 'k' ? "_n_per_m" : "_n_s_per_m";
    BOOST_TEST(result(host, std::string("micro_mortar_mortar_") + kEntries[k] + unit) == hand_mm[k],
               boost::test_tools::tolerance(1e-12));
  }
  const double E = 55e9, G = E / 2.5;
  BOOST_TEST(result(host, "micro_aggregate_mortar_k_mn_n_per_m") == 2 * E * E1 / (E + E1) * L,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(result(host, "micro_aggregate_mortar_k_ms_n_per_m") == 2 * G * E1 / (G * 1.25 + E1) * L,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(result(host, "micro_aggregate_mortar_c_ks_n_s_per_m") == eta2 * L / 1.25,
             boost::test_tools::tolerance(1e-12));

  // The difference is (printed - ours)/ours in the apparent units (springs in 1e6 N/m, dashpots in 1e8 N*s/m).
  BOOST_TEST(result(host, "table3_mortar_mortar_k_mn_rel_diff") == (2.20 - 2 * E1 * L / 1e6) / (2 * E1 * L / 1e6),
             boost::test_tools::tolerance(1e-9));
  BOOST_TEST(result(host, "table3_mortar_mortar_c_mn_rel_diff") == (40 - 2 * eta1 * L / 1e8) / (2 * eta1 * L / 1e8),
             boost::test_tools::tolerance(1e-9));
  // The blackboard carries the same SI values for later stages.
  const auto& bb = host.arrays.at("micro_mortar_mortar");
  BOOST_REQUIRE(bb.size() == 8u);
  BOOST_TEST(bb[0] == hand_mm[0], boost::test_tools::tolerance(1e-12));
}

// The Poisson's ratio is a real input: with nu = 0.25 in Eq. 1 the mortar shear spring is E1 L / 1.25,
// and Table 3's 0.73 no longer matches it (0.885 in MN/m).
BOOST_AUTO_TEST_CASE(poisson_ratio_changes_the_shear_entries) {
  const auto out = test_stage::out_dir("micro_parameters_nu");
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  test_stage::run(host, "micro_parameters", data_params({{"nu_mortar", num(0.25)}}));
  BOOST_TEST(result(host, "micro_mortar_mortar_k_ms_n_per_m") == 1105.924e3 / 1.25, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(result(host, "table3_mortar_mortar_k_ms_reproduced") == 0.0);
}

BOOST_AUTO_TEST_CASE(bad_table3_row_names_file_and_line) {
  const auto out = test_stage::out_dir("micro_parameters_bad");
  std::ofstream(out / "bad_table3.csv") << "contact_type,column,parameter,printed_value,printed_unit\n"
                                        << "Mortar-mortar,1,k_mni,2.20,MPa/m\n"
                                        << "Mortar-mortar,2,k_zzz,0.73,MPa/m\n";
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, out);
  std::string e;
  try {
    test_stage::run(host, "micro_parameters", data_params({{"table3", txt((out / "bad_table3.csv").string())}}));
  } catch (const std::exception& ex) {
    e = ex.what();
  }
  BOOST_TEST(e.find("bad_table3.csv:3") != std::string::npos, e);
  BOOST_TEST(e.find("k_zzz") != std::string::npos, e);
}
