// The conversion_calibration stage (the extension for micro_macro_scaling): every spring and dashpot of the
// Burger's contacts carries the factor, linear aggregate-aggregate contacts keep theirs, contacts that form
// later take the scaled set, factor 1 changes nothing. (Its effect on a DEM creep curve is measured by
// test_discrepancy_loop.)
#define BOOST_TEST_MODULE stage_conversion_calibration
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "test_stage_lattice_block.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;

namespace {

struct Specimen {
  creepdem::StageHost host;
  explicit Specimen(const std::function<int(const creepdem::Vec3&)>& phase = {})
      : host(test_stage::registry(), 5, 40.0, test_stage::out_dir("stage_conversion_calibration")) {
    test_block::fcc_block(host, 4, 4, 4, 1e-3, 2300.0, phase);
    test_stage::run(host, "contact_assignment");
  }
  std::vector<double> ratios(const char* name, int a, int b) const {
    return test_stage::contact_ratios(host.world, name, a, b);
  }
};

// Half the block aggregate (x < its middle), half mortar: all three phase pairs.
int half_and_half(const creepdem::Vec3& x) { return x.x() < 4e-3 * std::sqrt(0.5) ? 0 : 1; }

}  // namespace

BOOST_AUTO_TEST_CASE(every_burgers_spring_and_dashpot_carries_the_factor_and_linear_contacts_do_not) {
  Specimen s(half_and_half);
  test_stage::run(s.host, "conversion_calibration", {{"factor", num(2.5)}});
  for (const char* name : {"k_mn", "c_mn", "k_kn", "c_kn", "k_ms", "c_ms", "k_ks", "c_ks"})
    for (const auto& [a, b] : {std::pair{1, 1}, std::pair{0, 1}}) {
      const auto r = s.ratios(name, a, b);
      BOOST_TEST_CONTEXT(name << " between phases " << a << " and " << b) {
        BOOST_TEST_REQUIRE(!r.empty());
        for (double x : r) BOOST_TEST(x == 2.5, boost::test_tools::tolerance(1e-12));
      }
    }
  const auto lin = s.ratios("k_n", 0, 0);
  BOOST_TEST_REQUIRE(!lin.empty());
  for (double x : lin) BOOST_TEST(x == 1.0);
  BOOST_TEST(result(s.host, "conversion_factor") == 2.5);
  BOOST_TEST(result(s.host, "conversion_contacts_scaled") > 100.0);
  // A mortar-mortar contact that forms during the test takes the scaled set.
  const auto& W = s.host.world;
  const auto& a = W.particle_assign[creepdem::kMortar][creepdem::kMortar];
  const auto& m = W.models.at(size_t(a.model));
  const int idx = creepdem::param_index(*m.info, "c_kn");
  BOOST_TEST(m.params(a.param_set)[idx] / m.params(0)[idx] == 2.5, boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(factor_one_changes_nothing) {
  Specimen s;
  test_stage::run(s.host, "conversion_calibration", {{"factor", num(1.0)}});
  for (double x : s.ratios("k_mn", 1, 1)) BOOST_TEST(x == 1.0);
  BOOST_TEST(result(s.host, "conversion_contacts_scaled") == 0.0);
}
