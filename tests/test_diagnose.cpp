// `creepdem diagnose`: the diagnosis must name an effect hidden in "measured" data (diagnose_generator.hpp)
// without ever seeing the generator's choice, give a positive held-out gain for every effect and claim none
// for `none`; plus the noise estimate, the fitted uncertainties, the outputs and the input errors.
#define BOOST_TEST_MODULE diagnose
#include <boost/test/unit_test.hpp>
#include <creepdem/diagnose.hpp>
#include <creepdem/diagnose_fit.hpp>
#include <creepdem/diagnose_models.hpp>
#include <creepdem/errors.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include "diagnose_generator.hpp"

#include "test_files.hpp"

using namespace creepdem;
using test::Effect;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir(const std::string& name) {
  const fs::path p = fs::path(CREEPDEM_BINARY_DIR) / "test_scratch" / "diagnose" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

using test_files::slurp;

// The message of the Error `f` throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

struct Tally {
  int right = 0, total = 0;
  double min_gain = 1e9, min_snr = 1e9, min_confidence = 1e9;
};

// Diagnoses `draws` draws of every effect under protocol P; checks each and prints the accuracy per cause.
void check_draws(uint64_t seed, int draws, const test::Protocol& P, const std::vector<Effect>& effects,
                 const std::string& label) {
  std::mt19937_64 rng(seed);
  std::map<std::string, Tally> tally;
  for (int r = 0; r < draws; ++r)
    for (Effect e : effects) {
      const test::Draw d = test::generate(e, rng, P);
      const Diagnosis g = diagnose_curves(d.measured, d.simulated);
      const std::string hidden = test::cause_of(e);
      Tally& t = tally[hidden];
      ++t.total;
      t.right += g.cause == hidden;
      t.min_confidence = std::min(t.min_confidence, g.confidence);
      BOOST_TEST_CONTEXT(label << " draw " << r << ": hidden " << hidden << " (" << d.description << "), named "
                                << g.cause << ", evidence: " << g.evidence.back()) {
        BOOST_TEST(g.cause == hidden);
        if (e == Effect::none) {
          BOOST_TEST(!g.gain.has_value());  // nothing to recover: no gain is claimed
        } else {
          // The effect is large enough to matter: its RMS is above the noise's (the generator's ranges).
          BOOST_TEST(d.signal_to_noise > 1.0);
          BOOST_TEST(g.gain.has_value());
          if (g.gain) BOOST_TEST(*g.gain > 0.0);
          if (g.gain) t.min_gain = std::min(t.min_gain, *g.gain);
          t.min_snr = std::min(t.min_snr, d.signal_to_noise);
        }
      }
    }
  std::cout << label << ": accuracy per hidden cause\n";
  for (const auto& [cause, t] : tally)
    std::cout << "  " << cause << ": " << t.right << "/" << t.total << ", smallest confidence " << t.min_confidence
              << (cause == "none" ? std::string() : ", smallest held-out gain " + std::to_string(t.min_gain) +
                                                        ", smallest signal/noise " + std::to_string(t.min_snr))
              << "\n";
}

const std::vector<Effect> kAll(std::begin(test::kEffects), std::end(test::kEffects));

}  // namespace

// The acceptance test: 60 draws, 10 per cause, at 0.4/0.6/0.8 MPa, one hour of creep and one of recovery.
BOOST_AUTO_TEST_CASE(hidden_effects_are_named) { check_draws(20240611, 10, test::Protocol{}, kAll, "standard"); }

// Two temperatures (one Burger's material shifted between them) and simulated curves sampled on another grid
// (every 7 s, so no simulated sample falls on the unloading: the alignment must not interpolate across it).
BOOST_AUTO_TEST_CASE(two_temperatures_and_another_simulated_grid) {
  test::Protocol P;
  P.temperatures_c = {25, 40};
  P.dt = 20, P.sim_dt = 7;
  check_draws(77, 1, P, kAll, "two temperatures");
}

// Creep tests without recovery: every cause but viscoplastic_flow (which only a recovery can show).
BOOST_AUTO_TEST_CASE(creep_without_recovery) {
  test::Protocol P;
  P.t_load = 7200, P.t_recovery = 0;
  check_draws(5, 1, P, {Effect::none, Effect::scaling, Effect::spectrum, Effect::nonlinearity, Effect::tertiary},
              "creep only");
}

// A real but tiny mismatch (0.4% in magnitude against 1-2% noise) is statistically clear yet "agrees within
// its noise"; 5% is a scaling.
BOOST_AUTO_TEST_CASE(materiality_separates_tiny_from_real_mismatch) {
  std::mt19937_64 rng(3);
  test::Protocol P;
  P.dt = 15;
  const test::Draw d = test::generate(Effect::none, rng, P);
  for (double f : {1.004, 1.05}) {
    auto measured = d.measured;
    for (auto& c : measured)
      for (auto& e : c.strain) e *= f;
    const Diagnosis g = diagnose_curves(measured, d.simulated);
    BOOST_TEST_CONTEXT("factor " << f) {
      BOOST_TEST(g.candidates[1].cause == "micro_macro_scaling");
      BOOST_TEST(g.candidates[1].score > 0.5);  // the BIC alone prefers a scaling in both cases
      BOOST_TEST(g.cause == (f < 1.01 ? "none" : "micro_macro_scaling"));
    }
  }
}

// The noise model (second differences) against the generator's noise.
BOOST_AUTO_TEST_CASE(noise_estimate_matches_the_generated_noise) {
  std::mt19937_64 rng(11);
  for (int k = 0; k < 3; ++k) {
    const test::Draw d = test::generate(Effect::none, rng);
    const Diagnosis g = diagnose_curves(d.measured, d.simulated);
    BOOST_TEST_CONTEXT("draw " << k) {
      BOOST_TEST(g.noise.rel == d.noise_rel, boost::test_tools::tolerance(0.15));
      // At a typical strain (2e-3) the estimated sd is within 15% of the true one.
      const double truth = std::hypot(d.noise_abs, d.noise_rel * 2e-3);
      BOOST_TEST(g.noise.sd(2e-3) == truth, boost::test_tools::tolerance(0.15));
    }
  }
}

// The scaling factor and its standard error: over 24 draws (each its own material, factor and noise), the
// z-scores (estimate - hidden factor) / reported standard error scatter like a unit normal, so the
// uncertainties from the Jacobian are neither too small nor too large.
BOOST_AUTO_TEST_CASE(fitted_factor_and_its_uncertainty) {
  std::mt19937_64 rng(2);
  std::vector<double> z;
  for (int k = 0; k < 24; ++k) {
    const test::Draw d = test::generate(Effect::scaling, rng);
    const Diagnosis g = diagnose_curves(d.measured, d.simulated);
    BOOST_REQUIRE(g.extended.parameters.size() == 1u);
    const auto& p = g.extended.parameters[0];
    BOOST_TEST_CONTEXT("draw " << k << " (" << d.description << ")") {
      BOOST_TEST(p.name == "factor");
      BOOST_TEST(std::isfinite(p.std_error));
      BOOST_TEST(p.value == d.magnitude, boost::test_tools::tolerance(0.01));
    }
    z.push_back((p.value - d.magnitude) / p.std_error);
  }
  double m = 0, v = 0;
  for (double x : z) m += x / double(z.size());
  for (double x : z) v += (x - m) * (x - m) / double(z.size() - 1);
  std::cout << "scaling factor z-scores: mean " << m << ", sd " << std::sqrt(v) << " over " << z.size() << " draws\n";
  BOOST_TEST(std::abs(m) < 0.75);  // 3 standard errors of a mean of 24 unit normals: 0.61
  BOOST_TEST(std::sqrt(v) > 0.6);
  BOOST_TEST(std::sqrt(v) < 1.6);
}

// Burger's parameters from noise-free curves: the fitter converges to the generating values.
BOOST_AUTO_TEST_CASE(fitter_recovers_burgers_parameters) {
  const test::gen::Burgers b{700, 4.4e6, 320, 620};
  std::vector<Curve> measured, simulated;
  for (double s : {0.4, 0.8}) {
    Curve c;
    c.name = "s" + std::to_string(int(s * 100));
    for (double t = 0; t <= 7200; t += 20) {
      c.time_s.push_back(t), c.stress_mpa.push_back(t < 3600 ? s : 0.0), c.temperature_c.push_back(40);
      c.strain.push_back(test::gen::linear_strain(b, s, t, 3600) * (1 + 1e-9 * std::sin(t)));  // ~no noise
    }
    measured.push_back(c), simulated.push_back(c);
  }
  const auto d = diagnose::prepare_data(measured, simulated, "m", "s");
  const std::vector<char> all(d.curves.size(), 1);
  diagnose::FitResult fit;
  diagnose::start_info(d, all, &fit);
  BOOST_TEST(fit.value[0] == b.E1, boost::test_tools::tolerance(1e-5));
  BOOST_TEST(fit.value[1] == b.eta1, boost::test_tools::tolerance(1e-5));
  BOOST_TEST(fit.value[2] == b.E2, boost::test_tools::tolerance(1e-5));
  BOOST_TEST(fit.value[3] == b.tau2, boost::test_tools::tolerance(1e-5));
}

// base: the raw simulation's misfit (the same times here), by hand.
BOOST_AUTO_TEST_CASE(base_error_is_the_simulation_misfit) {
  std::mt19937_64 rng(9);
  const test::Draw d = test::generate(Effect::spectrum, rng);
  const Diagnosis g = diagnose_curves(d.measured, d.simulated);
  double sse = 0, ss = 0;
  size_t n = 0;
  for (size_t k = 0; k < d.measured.size(); ++k)
    for (size_t i = 0; i < d.measured[k].size(); ++i) {
      sse += std::pow(d.measured[k].strain[i] - d.simulated[k].strain[i], 2);
      ss += std::pow(d.measured[k].strain[i], 2), ++n;
    }
  BOOST_TEST(g.base.rmse == std::sqrt(sse / double(n)), boost::test_tools::tolerance(1e-9));
  BOOST_TEST(g.base.rmse_relative == std::sqrt(sse / ss), boost::test_tools::tolerance(1e-9));
  BOOST_TEST(g.samples == n);
}

// One curve: nothing can be held out, so no gain is claimed even for a real effect, and the note says why.
BOOST_AUTO_TEST_CASE(single_curve_has_no_held_out_gain) {
  std::mt19937_64 rng(8);
  test::Protocol P;
  P.stresses_mpa = {0.6};
  const test::Draw d = test::generate(Effect::scaling, rng, P);
  const Diagnosis g = diagnose_curves(d.measured, d.simulated);
  BOOST_TEST(g.cause == "micro_macro_scaling");
  BOOST_TEST(!g.gain.has_value());
  BOOST_TEST(g.gain_note.find("no curve can be held out") != std::string::npos, g.gain_note);
  BOOST_TEST(!std::isfinite(g.extended.rmse_heldout));
}

// diagnosis.json and report.html from files on disk, with and without gnuplot.
BOOST_AUTO_TEST_CASE(outputs_from_files) {
  const fs::path dir = scratch_dir("outputs");
  std::mt19937_64 rng(4);
  const test::Draw d = test::generate(Effect::viscoplastic, rng);
  write_curves(dir / "measured.csv", d.measured);
  write_curves(dir / "simulated.csv", d.simulated);
  const Diagnosis g = diagnose_files(dir / "measured.csv", dir / "simulated.csv");
  BOOST_TEST(g.cause == "viscoplastic_flow");
  write_diagnosis(g, dir / "out");
  const std::string json = slurp(dir / "out" / "diagnosis.json");
  for (const char* key : {"\"cause\": \"viscoplastic_flow\"", "\"confidence\":", "\"evidence\":", "\"candidates\":",
                          "\"base\":", "\"extended\":", "\"gain\":", "\"rmse_heldout_strain\":", "\"std_error\":"})
    BOOST_TEST(json.find(key) != std::string::npos, key);
  for (const char* cause : diagnose::kCauses) BOOST_TEST(json.find(std::string("\"cause\": \"") + cause) != std::string::npos, cause);
  const std::string html = slurp(dir / "out" / "report.html");
  const bool have_gnuplot = std::system("command -v gnuplot >/dev/null 2>&1") == 0;
  if (have_gnuplot) {
    BOOST_TEST(html.find("data:image/png;base64,") != std::string::npos);
    BOOST_TEST(fs::file_size(dir / "out" / "figures" / "strain.png") > 1000u);
  } else {
    BOOST_TEST(html.find("was not found") != std::string::npos);
  }
  // Without gnuplot: the report says so instead of the figures, and nothing throws.
  DiagnoseOptions no_plot;
  no_plot.gnuplot = "/nonexistent/gnuplot";
  write_diagnosis(g, dir / "out2", no_plot);
  const std::string html2 = slurp(dir / "out2" / "report.html");
  BOOST_TEST(html2.find("was not found") != std::string::npos);
  BOOST_TEST(html2.find("data:image/png") == std::string::npos);
  BOOST_TEST(fs::exists(dir / "out2" / "figures" / "diagnosis.gp"));  // the data and script are still there

  // `none`: gain null in the JSON, with the reason.
  const test::Draw n = test::generate(Effect::none, rng);
  const Diagnosis gn = diagnose_curves(n.measured, n.simulated);
  BOOST_TEST(gn.cause == "none");
  const std::string jn = diagnosis_json(gn);
  BOOST_TEST(jn.find("\"gain\": null") != std::string::npos);
  BOOST_TEST(jn.find("no gain is claimed") != std::string::npos);
}

// Inconsistent inputs: each error names the file and the line.
BOOST_AUTO_TEST_CASE(inconsistent_inputs_name_file_and_line) {
  const fs::path dir = scratch_dir("inputs");
  std::mt19937_64 rng(6);
  const test::Draw d = test::generate(Effect::none, rng);
  const fs::path m = dir / "m.csv", s = dir / "s.csv";
  auto run = [&](const std::vector<Curve>& mc, const std::vector<Curve>& sc) {
    write_curves(m, mc);
    write_curves(s, sc);
    return error_of([&] { diagnose_files(m, s); });
  };
  const size_t rows0 = d.measured[0].size();
  {  // a measured curve the simulated file lacks: named with the line of its first row
    auto sc = d.simulated;
    sc.erase(sc.begin() + 1);
    const std::string e = run(d.measured, sc);
    BOOST_TEST(e.find(m.string() + ":" + std::to_string(2 + rows0)) != std::string::npos, e);
    BOOST_TEST(e.find(d.measured[1].name) != std::string::npos, e);
  }
  {  // a simulated curve the measured file lacks
    auto mc = d.measured;
    mc.pop_back();
    const std::string e = run(mc, d.simulated);
    BOOST_TEST(e.find(s.string() + ":" + std::to_string(2 + 2 * d.simulated[0].size())) != std::string::npos, e);
  }
  {  // measured samples beyond the simulated range
    auto sc = d.simulated;
    for (auto& c : sc) {
      const size_t keep = c.size() / 2;
      c.time_s.resize(keep), c.stress_mpa.resize(keep), c.temperature_c.resize(keep), c.strain.resize(keep);
    }
    const std::string e = run(d.measured, sc);
    BOOST_TEST(e.find(m.string() + ":") != std::string::npos, e);
    BOOST_TEST(e.find("outside the simulated curve") != std::string::npos, e);
  }
  {  // different loading stresses for the same curve
    auto sc = d.simulated;
    for (auto& v : sc[0].stress_mpa) v *= 1.5;
    const std::string e = run(d.measured, sc);
    BOOST_TEST(e.find("loading stress") != std::string::npos, e);
    BOOST_TEST(e.find(m.string() + ":2") != std::string::npos, e);
    BOOST_TEST(e.find(s.string() + ":2") != std::string::npos, e);
  }
  {  // a malformed measured file: the reader's error, with file and line
    write_curves(s, d.simulated);
    std::ofstream(m) << "curve,time_s,stress_mpa,temperature_c,strain\na,0,0.6,40,0.001\na,10,0.6,40,abc\n";
    const std::string e = error_of([&] { diagnose_files(m, s); });
    BOOST_TEST(e.find(m.string() + ":3") != std::string::npos, e);
  }
  {  // a curve never loaded
    auto mc = d.measured;
    for (auto& v : mc[0].stress_mpa) v = 0;
    const std::string e = run(mc, d.simulated);
    BOOST_TEST(e.find("never loaded") != std::string::npos, e);
  }
}

// The command line: `creepdem diagnose --measured --simulated --out` names the hidden cause and writes both
// files; without --simulated or --pipeline it refuses with a clear message.
BOOST_AUTO_TEST_CASE(command_line) {
  const fs::path dir = scratch_dir("cli");
  std::mt19937_64 rng(11);
  const test::Draw d = test::generate(Effect::tertiary, rng);
  write_curves(dir / "measured.csv", d.measured);
  write_curves(dir / "simulated.csv", d.simulated);
  const std::string exe = CREEPDEM_BINARY_DIR "/bin/creepdem";
  const std::string cmd = exe + " diagnose --gnuplot '' --measured " + (dir / "measured.csv").string() +
                          " --simulated " + (dir / "simulated.csv").string() + " --out " + (dir / "out").string() +
                          " > " + (dir / "stdout.txt").string() + " 2>&1";
  BOOST_REQUIRE_EQUAL(std::system(cmd.c_str()), 0);
  BOOST_TEST(slurp(dir / "out" / "diagnosis.json").find("\"cause\": \"tertiary_damage\"") != std::string::npos);
  BOOST_TEST(fs::exists(dir / "out" / "report.html"));
  BOOST_TEST(slurp(dir / "stdout.txt").find("cause: tertiary_damage") != std::string::npos);
  const std::string bad = exe + " diagnose --measured " + (dir / "measured.csv").string() + " --out " +
                          (dir / "out3").string() + " 2> " + (dir / "stderr.txt").string();
  BOOST_TEST(std::system(bad.c_str()) != 0);
  BOOST_TEST(slurp(dir / "stderr.txt").find("--simulated") != std::string::npos);
}
