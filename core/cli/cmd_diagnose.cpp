// `creepdem diagnose --measured M.csv (--simulated S.csv | --pipeline P.yaml) --out DIR`: what the simulation
// gets wrong against measured creep curves, the cause, the extended model for it and its gain on held-out
// curves (diagnose.hpp). Writes DIR/diagnosis.json and DIR/report.html.
//
// With --pipeline, the simulated curves are made first: one run of P per measured curve, at that curve's
// temperature, load, hold and recovery (overrides of settings.temperature_c and of the stage named
// `loading`: stress, duration, recovery, curve), into DIR/simulation/<curve>/; their curves are gathered,
// named as the measured ones, in DIR/simulated.csv.
#include <creepdem/curves.hpp>
#include <creepdem/diagnose.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/runner.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "commands.hpp"

namespace creepdem::cli {

namespace fs = std::filesystem;

namespace {
struct DiagnoseArgs {
  std::string measured, simulated, pipeline, out = "diagnosis", gnuplot = "gnuplot";
  double materiality = 0.25;
  int threads = 0;
};

// The test a measured curve records: load (its largest stress), how long it was held at load after the
// ramp, and how long it was followed at (near) zero stress.
struct Conditions {
  double temperature_c = 0, stress_mpa = 0, ramp_s = 0, hold_s = 0, recovery_s = 0;
};

Conditions conditions_of(const Curve& c, const std::string& file) {
  Conditions k;
  k.stress_mpa = *std::max_element(c.stress_mpa.begin(), c.stress_mpa.end());
  if (!(k.stress_mpa > 0))
    throw Error(fmt::format("{}: curve '{}' never has a positive stress_mpa: no creep test to simulate", file, c.name));
  k.temperature_c = c.temperature_c.front();
  // Rows at half the load or more; the curve has at least one (its largest stress).
  size_t first_loaded = c.size(), last_loaded = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.stress_mpa[i] >= 0.5 * k.stress_mpa) {
      first_loaded = std::min(first_loaded, i);
      last_loaded = i;
    }
  const double t0 = c.time_s.front();
  k.ramp_s = std::max(1.0, c.time_s[first_loaded] - t0);
  k.hold_s = c.time_s[last_loaded] - t0;
  k.recovery_s = last_loaded + 1 < c.size() ? c.time_s.back() - c.time_s[last_loaded] : 0.0;
  return k;
}

// Runs `pipeline` once per measured curve and writes the gathered simulated curves; returns their file.
fs::path simulate(const DiagnoseArgs& a, const Common& common) {
  const auto measured = read_curves(a.measured);
  PluginRegistry reg(common.plugin_dirs());
  std::vector<Curve> simulated;
  for (size_t k = 0; k < measured.size(); ++k) {
    const Curve& m = measured[k];
    const Conditions c = conditions_of(m, a.measured);
    const Overrides o = {
        {"settings.temperature_c", fmt::format("{}", c.temperature_c)},
        {"stages.loading.stress", fmt::format("{} MPa", c.stress_mpa)},
        {"stages.loading.ramp_time", fmt::format("{} s", c.ramp_s)},
        {"stages.loading.duration", fmt::format("{} s", std::max(c.hold_s - c.ramp_s, 1.0))},
        {"stages.loading.recovery", fmt::format("{} s", c.recovery_s)},
        {"stages.loading.curve", m.name},
    };
    fmt::print("diagnose: simulating curve {}/{} '{}': {} C, {} MPa, hold {} s, recovery {} s\n", k + 1,
               measured.size(), m.name, c.temperature_c, c.stress_mpa, c.hold_s, c.recovery_s);
    RunOptions opt;
    opt.out_dir = fs::path(a.out) / "simulation" / fmt::format("{:03d}", k + 1);
    opt.threads = a.threads;
    opt.quiet = true;
    opt.snapshots = false;
    opt.report = false;
    try {
      run_pipeline_file(a.pipeline, reg, o, opt);
    } catch (const Error& e) {
      throw Error(fmt::format("simulating measured curve '{}' with {}: {}", m.name, a.pipeline, e.what()));
    }
    bool found = false;
    for (auto& s : read_curves(opt.out_dir / "curves.csv"))
      if (s.name == m.name) simulated.push_back(std::move(s)), found = true;
    if (!found)
      throw Error(fmt::format("{}: the run of {} wrote no curve named '{}' (its loading stage must be named "
                              "'loading' and write the curve named by its 'curve' parameter)",
                              (opt.out_dir / "curves.csv").string(), a.pipeline, m.name));
  }
  const fs::path file = fs::path(a.out) / "simulated.csv";
  write_curves(file, simulated);
  return file;
}
}  // namespace

std::function<int()> add_diagnose_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<DiagnoseArgs>();
  auto* sub = app.add_subcommand("diagnose", "name what a simulation gets wrong against measured creep curves");
  sub->add_option("--measured", a->measured, "measured curves (curve format)")->required()->check(CLI::ExistingFile);
  auto* sim = sub->add_option("--simulated", a->simulated, "simulated curves, same curve names (curve format)")
                  ->check(CLI::ExistingFile);
  auto* pipe = sub->add_option("--pipeline", a->pipeline,
                               "pipeline to simulate every measured curve with (a stage named 'loading')")
                   ->check(CLI::ExistingFile);
  sim->excludes(pipe);
  pipe->excludes(sim);
  sub->add_option("--out", a->out, "output folder (default: diagnosis)");
  sub->add_option("--threads", a->threads, "OpenMP threads of the simulations (default: all cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--materiality", a->materiality,
                  "explained misfit, in noise variances per sample, needed to name an effect (default 0.25)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--gnuplot", a->gnuplot, "gnuplot command for the figures (empty: none)");
  return [a, &common]() {
    if (a->simulated.empty() && a->pipeline.empty())
      throw Error("diagnose: give --simulated S.csv (curves a run predicted) or --pipeline P.yaml (run it first)");
    DiagnoseOptions opt;
    opt.materiality = a->materiality;
    opt.gnuplot = a->gnuplot;
    const fs::path simulated = a->pipeline.empty() ? fs::path(a->simulated) : simulate(*a, common);
    const Diagnosis d = diagnose_files(a->measured, simulated, opt);
    write_diagnosis(d, a->out, opt);
    fmt::print("cause: {} (confidence {:.3f})\n", d.cause, d.confidence);
    for (const auto& e : d.evidence) fmt::print("  {}\n", e);
    if (d.gain)
      fmt::print("extended model {}: held-out gain {:.3f}\n", d.extended.model, *d.gain);
    else
      fmt::print("extended model {}: {}\n", d.extended.model, d.gain_note);
    fmt::print("wrote {}/diagnosis.json and {}/report.html\n", a->out, a->out);
    return 0;
  };
}

}  // namespace creepdem::cli
