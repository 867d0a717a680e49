// The weibull stage (Eq. 3): the factors it applies to the contacts have the mean and coefficient of variation
// of a unit-mean Weibull distribution (within 3% for m = 2, 5, 10, on ~24000 contacts), every Burger's
// parameter of a mortar contact carries the same factor, aggregate-mortar springs follow Eq. 2, m = inf
// changes nothing, m <= 0 is refused, and the draws are reproducible.
#define BOOST_TEST_MODULE stage_weibull
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>
#include <vector>

#include "test_stage_lattice_block.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

double theory_cv(double m) {
  const double g1 = std::tgamma(1 + 1 / m);
  return std::sqrt(std::tgamma(1 + 2 / m) / (g1 * g1) - 1);
}

struct Specimen {
  creepdem::StageHost host;
  explicit Specimen(int cells, uint64_t seed = 3, const std::function<int(const creepdem::Vec3&)>& phase = {})
      : host(test_stage::registry(), seed, 40.0, test_stage::out_dir("stage_weibull")) {
    test_block::fcc_block(host, cells, cells, cells, 1e-3, 2300.0, phase);
    test_stage::run(host, "contact_assignment");
  }
  std::vector<double> ratios(const char* name, int a, int b) const {
    return test_stage::contact_ratios(host.world, name, a, b);
  }
};

void mean_cv(const std::vector<double>& v, double& mean, double& cv) {
  mean = 0;
  for (double x : v) mean += x;
  mean /= double(v.size());
  double var = 0;
  for (double x : v) var += (x - mean) * (x - mean);
  cv = std::sqrt(var / double(v.size() - 1)) / mean;
}

}  // namespace

BOOST_AUTO_TEST_CASE(factor_moments_match_the_weibull_distribution) {
  for (double m : {2.0, 5.0, 10.0}) {
    Specimen s(10);  // 4000 spheres, ~24000 mortar-mortar contacts
    test_stage::run(s.host, "weibull", {{"m", num(m)}, {"target", txt("mortar")}});
    const auto f = s.ratios("k_mn", 1, 1);
    BOOST_TEST_REQUIRE(f.size() > 20000u);
    double mean, cv;
    mean_cv(f, mean, cv);
    BOOST_TEST_MESSAGE("m = " << m << ": " << f.size() << " contacts, mean " << mean << ", CV " << cv << " (theory "
                              << theory_cv(m) << ")");
    BOOST_TEST(mean == 1.0, boost::test_tools::tolerance(0.03));
    BOOST_TEST(cv == theory_cv(m), boost::test_tools::tolerance(0.03));
    BOOST_TEST(result(s.host, "weibull_factor_mean") == mean, boost::test_tools::tolerance(1e-9));
    BOOST_TEST(result(s.host, "weibull_factor_cv") == cv, boost::test_tools::tolerance(1e-9));
    // All eight Burger's values of a contact carry the same factor (time constants unchanged).
    const auto c = s.ratios("c_ks", 1, 1);
    double worst = 0;
    for (size_t k = 0; k < f.size(); ++k) worst = std::max(worst, std::abs(c[k] / f[k] - 1));
    BOOST_TEST(worst < 1e-12);
  }
}

BOOST_AUTO_TEST_CASE(aggregate_target_scales_the_aggregate_modulus_through_eq2) {
  // Lower half aggregate, upper half mortar.
  Specimen s(6, 5, [](const creepdem::Vec3& x) { return x.z() < 4.2e-3 ? 0 : 1; });
  test_stage::run(s.host, "weibull", {{"m", num(3.0)}, {"target", txt("aggregate")}});
  const auto aa = s.ratios("k_n", 0, 0), aa_s = s.ratios("k_s", 0, 0);
  BOOST_TEST_REQUIRE(aa.size() > 100u);
  double worst = 0;
  for (size_t k = 0; k < aa.size(); ++k) worst = std::max(worst, std::abs(aa_s[k] / aa[k] - 1));
  BOOST_TEST(worst < 1e-12);  // k_n and k_s x the same factor
  double mean, cv;
  mean_cv(aa, mean, cv);
  BOOST_TEST(cv > 0.2);  // heterogeneous (theory 0.36 at m = 3)
  // Aggregate-mortar: k_mn = 2 u E E1 L/(u E + E1) changes little (E >> E1); the mortar's terms not at all.
  const auto am = s.ratios("k_mn", 0, 1), am_c = s.ratios("c_mn", 0, 1);
  BOOST_TEST_REQUIRE(am.size() > 10u);
  const double E = 55e9, E1 = 1105.924e6;
  double lo = 1e9, hi = 0, worst_c = 0;
  for (size_t k = 0; k < am.size(); ++k) {
    lo = std::min(lo, am[k]), hi = std::max(hi, am[k]);
    worst_c = std::max(worst_c, std::abs(am_c[k] - 1));
  }
  BOOST_TEST(worst_c == 0.0);
  // u in (0, inf) maps to a ratio in ((E + E1)/E ... ) bounded by (E + E1)/E for u -> inf.
  BOOST_TEST(hi < (E + E1) / E);
  BOOST_TEST(lo > 0.0);
  BOOST_TEST(hi - lo > 1e-4);
  const auto mm = s.ratios("k_mn", 1, 1);
  for (double r : mm) BOOST_TEST(r == 1.0);
}

BOOST_AUTO_TEST_CASE(uniform_and_invalid_homogeneity) {
  Specimen s(3);
  test_stage::run(s.host, "weibull", {{"target", txt("mortar")}});  // m omitted: inf
  for (uint32_t set : s.host.world.pairs.param_set) BOOST_TEST(set == 0u);
  BOOST_TEST(result(s.host, "weibull_contacts_modified") == 0.0);
  for (double bad : {0.0, -1.0}) {
    bool refused = false;
    try {
      test_stage::run(s.host, "weibull", {{"m", num(bad)}});
    } catch (const std::exception& e) {
      refused = std::string(e.what()).find("m") != std::string::npos;
    }
    BOOST_TEST(refused);
  }
}

BOOST_AUTO_TEST_CASE(draws_are_reproducible_per_seed_and_per_particle_mode_shares_factors) {
  Specimen a(3, 11), b(3, 11), c(3, 12);
  for (auto* s : {&a, &b, &c}) test_stage::run(s->host, "weibull", {{"m", num(4.0)}, {"target", txt("mortar")}});
  BOOST_TEST(a.ratios("k_mn", 1, 1) == b.ratios("k_mn", 1, 1), boost::test_tools::per_element());
  BOOST_TEST((a.ratios("k_mn", 1, 1) != c.ratios("k_mn", 1, 1)));
  // Per particle: one factor per sphere, a contact takes the harmonic mean of its two spheres' factors, so
  // the contact factors spread less than the sphere factors.
  Specimen p(6, 13);
  test_stage::run(p.host, "weibull", {{"m", num(2.0)}, {"target", txt("mortar")}, {"mode", txt("particle")}});
  BOOST_TEST(result(p.host, "weibull_sample_count") == double(p.host.world.particles.size()));
  double mean, cv;
  mean_cv(p.ratios("k_mn", 1, 1), mean, cv);
  BOOST_TEST(cv < result(p.host, "weibull_factor_cv"));
  BOOST_TEST(cv > 0.1);
}
