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
#include <creepdem/discrepancy.hpp>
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

// Runs `pipeline` once per measured curve and writes the gathered simulated curves; returns their file.
fs::path simulate(const DiagnoseArgs& a, const Common& common) {
  const auto measured = read_curves(a.measured);
  PluginRegistry reg(common.plugin_dirs());
  std::vector<size_t> all(measured.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = k;
  RunOptions opt;
  opt.threads = a.threads;
  fmt::print("diagnose: simulating {} measured curves with {}\n", measured.size(), a.pipeline);
  const auto simulated =
      simulate_measured(measured, a.measured, all, a.pipeline, reg, {}, fs::path(a.out) / "simulation", opt);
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
