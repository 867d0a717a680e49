// The postprocess stage on synthetic creep curves: the exact response of a Burger's body to the loading stage's
// schedule (linear ramp, then hold; Boltzmann superposition), so every fitted and derived number has a known
// answer. Also the fitter on its own, with noise.
#define BOOST_TEST_MODULE stage_postprocess
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "../plugins/stage_postprocess/burgers_fit.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;

namespace {

struct Burgers {
  double E1, E2, eta1, eta2;
  double J(double t) const { return t <= 0 ? 0 : 1 / E1 + t / eta1 - std::expm1(-E2 * t / eta2) / E2; }
  // Strain under a stress ramped linearly from 0 to sigma over tr, then held: (sigma/tr) int_0^min(t,tr) J(t-s) ds.
  double ramp_response(double sigma, double tr, double t) const {
    const double tau = eta2 / E2, s = std::min(t, tr);
    // int_0^s J(t - u) du with J = 1/E1 + x/eta1 + (1 - e^{-x/tau})/E2, x = t - u in [t - s, t].
    const double lo = t - s;
    const double I =
        s / E1 + (t * t - lo * lo) / (2 * eta1) + (s - tau * (std::exp(-lo / tau) - std::exp(-t / tau))) / E2;
    return sigma / tr * I;
  }
};

// A mixture at 40 C in the paper's range (mixture-level values from its creep rates).
const Burgers kMix{2.0e9, 1.5e9, 4.4e12, 1.7e11};

void write_curve(creepdem::StageHost& host, const Burgers& b, double sigma, double tr, double hold, double dt_out) {
  std::vector<double> t, e, s;
  for (double x = 0; x <= tr + hold + 1e-9; x += (x < tr ? tr / 20 : dt_out)) {
    t.push_back(x), e.push_back(b.ramp_response(sigma, tr, x)), s.push_back(sigma * std::min(1.0, x / tr));
  }
  host.arrays["creep_time_s"] = t;
  host.arrays["creep_strain"] = e;
  host.arrays["creep_stress_pa"] = s;
  host.arrays["creep_schedule"] = {sigma, tr, hold, 0, 0, 0.08, 1.6e-3, 40, 0};
}

}  // namespace

BOOST_AUTO_TEST_CASE(fit_recovers_the_burgers_parameters_of_an_exact_curve) {
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, test_stage::out_dir("stage_postprocess"));
  const double sigma = 0.6e6, tr = 10, hold = 10800;
  write_curve(host, kMix, sigma, tr, hold, 30);
  test_stage::run(host, "postprocess");
  const auto tol = boost::test_tools::tolerance(0.005);
  BOOST_TEST(result(host, "burgers_fit_E1_pa") == kMix.E1, tol);
  BOOST_TEST(result(host, "burgers_fit_E2_pa") == kMix.E2, tol);
  BOOST_TEST(result(host, "burgers_fit_eta1_pa_s") == kMix.eta1, tol);
  BOOST_TEST(result(host, "burgers_fit_eta2_pa_s") == kMix.eta2, tol);
  BOOST_TEST(result(host, "burgers_fit_r2") > 0.999999);
  // Rates: the fit's sigma (1/eta1 + 1/eta2) and sigma/eta1; the last third of a 3 h hold is ~100 retardation
  // times after loading, so its straight-line slope is sigma/eta1.
  BOOST_TEST(result(host, "creep_rate_initial_fit_per_s") == sigma * (1 / kMix.eta1 + 1 / kMix.eta2), tol);
  BOOST_TEST(result(host, "creep_rate_isokinetic_per_s") == sigma / kMix.eta1, tol);
  BOOST_TEST(result(host, "creep_rate_isokinetic_fit_per_s") == sigma / kMix.eta1, tol);
  // The first 60 s: the mean slope of the exact curve over [tr, tr + 60].
  const double slope60 = (kMix.ramp_response(sigma, tr, tr + 60) - kMix.ramp_response(sigma, tr, tr)) / 60;
  BOOST_TEST(result(host, "creep_rate_initial_per_s") == slope60, boost::test_tools::tolerance(0.02));
  // End of the deceleration stage: rate within 10% of sigma/eta1, i.e. (sigma/eta2) e^{-t/tau} = 0.1 sigma/eta1.
  const double tau = kMix.eta2 / kMix.E2, t_iso = tr / 2 + tau * std::log(kMix.eta1 / (0.1 * kMix.eta2));
  BOOST_TEST(result(host, "creep_stage_deceleration_end_s") == t_iso, tol);
  BOOST_TEST(result(host, "isokinetic_stage_reached") == 1.0);
  const double eps_end = kMix.ramp_response(sigma, tr, tr + hold);
  BOOST_TEST(result(host, "creep_compliance_end_of_hold_per_mpa") == eps_end / 0.6, boost::test_tools::tolerance(1e-9));
  // The compliance file: a header and one row per sample.
  std::ifstream in(test_stage::out_dir("stage_postprocess") / "compliance.csv");
  std::string line;
  size_t rows = 0;
  std::getline(in, line);
  BOOST_TEST(line == "time_s,strain,compliance_per_mpa,burgers_fit_strain");
  while (std::getline(in, line)) ++rows;
  BOOST_TEST(rows == host.arrays.at("creep_time_s").size());
}

BOOST_AUTO_TEST_CASE(a_short_hold_does_not_reach_the_isokinetic_stage) {
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, test_stage::out_dir("stage_postprocess"));
  write_curve(host, kMix, 0.6e6, 10, 300, 5);
  test_stage::run(host, "postprocess", {{"compliance_file", test_stage::txt("")}});
  BOOST_TEST(result(host, "isokinetic_stage_reached") == 0.0);
  BOOST_TEST(result(host, "creep_stage_deceleration_end_s") == 310.0);
}

BOOST_AUTO_TEST_CASE(fitter_with_noise_keeps_r2_below_one_and_parameters_close) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1e-6);
  std::vector<double> t, y;
  const double sigma = 0.6e6;
  for (int k = 0; k <= 360; ++k) {
    t.push_back(30.0 * k);
    y.push_back(sigma * kMix.J(t.back() + 1e-9) + noise(rng));
  }
  const auto fit = creepdem::fit::burgers(t, y, 1.0, 1e7);
  BOOST_TEST(fit.ok);
  BOOST_TEST(fit.r2 < 1.0);
  BOOST_TEST(fit.r2 > 0.9999);
  BOOST_TEST(fit.eta1(sigma) == kMix.eta1, boost::test_tools::tolerance(0.02));
  BOOST_TEST(fit.tau == kMix.eta2 / kMix.E2, boost::test_tools::tolerance(0.05));
  const auto line = creepdem::fit::line(t, y, 7200, 10800);
  BOOST_TEST(line.slope == sigma / kMix.eta1, boost::test_tools::tolerance(0.02));
}
