// `creepdem run PIPELINE.yaml [--out DIR] [--set key.path=value ...] [--threads N] [--jobs N] [--seed N] [--fidelity F]`
// and `creepdem validate PIPELINE.yaml [--set ...]`.
#include <creepdem/errors.hpp>
#include <creepdem/pipeline.hpp>
#include <creepdem/ranks.hpp>
#include <creepdem/report.hpp>
#include <creepdem/runner.hpp>
#include <fmt/format.h>

#include <filesystem>
#include <functional>

#include "commands.hpp"

namespace creepdem::cli {

namespace {
struct RunArgs {
  std::string pipeline, out, fidelity, specimen_cache, specimen, save_specimen;
  std::vector<std::string> sets;
  int threads = 0, jobs = 1, sweep_member = -1;
  int64_t seed = -1;
  bool quiet = false, no_snapshots = false, no_report = false, resume = false, no_specimen_cache = false;
  double checkpoint_interval = 60;
  Overrides overrides() const {
    Overrides o;
    if (!fidelity.empty()) o.emplace_back("settings.fidelity", fidelity);
    if (seed >= 0) o.emplace_back("settings.seed", std::to_string(seed));
    for (const auto& s : sets) o.push_back(parse_override(s));
    return o;
  }
};
// Every error of a run or validate names the pipeline file, also those about the command line (--set) or the
// output folder, so a message in a batch log says which of many runs it belongs to.
int naming_file(const std::string& pipeline, const std::function<int()>& body) {
  try {
    return body();
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find(pipeline) != std::string::npos) throw;
    throw Error(pipeline + ": " + what);
  }
}
}  // namespace

std::function<int()> add_run_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("run", "run a pipeline file (a study, a sweep, or a list of studies)");
  sub->add_option("pipeline", a->pipeline, "pipeline YAML file")->required()->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "output folder (default results/<pipeline name>)");
  sub->add_option("--set", a->sets, "override a value: settings.seed=2, stages.loading.stress=0.8MPa")->take_all();
  sub->add_option("--threads", a->threads, "OpenMP threads (default: all cores)")->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", a->seed, "random seed (same as --set settings.seed=N)")->check(CLI::NonNegativeNumber);
  sub->add_option("--fidelity", a->fidelity, "quick | default | full")->check(CLI::IsMember({"quick", "default", "full"}));
  sub->add_flag("--quiet", a->quiet, "no progress display");
  sub->add_flag("--no-snapshots", a->no_snapshots, "skip the VTK/HDF5 particle snapshots");
  sub->add_flag("--no-report", a->no_report, "skip the report (make it later with `creepdem report DIR`)");
  sub->add_flag("--resume", a->resume,
                "continue an interrupted run from OUT/checkpoint.h5 (written after every stage, and inside the "
                "loading stage every --checkpoint-interval s); finished sweep members are never rerun");
  sub->add_option("--checkpoint-interval", a->checkpoint_interval,
                  "seconds of wall time between checkpoints inside a long stage (default 60; 0: at every safe "
                  "point)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--specimen-cache", a->specimen_cache,
                  "folder of prepared specimens to share between runs and keep (default: a sweep or a list of "
                  "studies shares its own, OUT/specimen_cache, removed when it finishes)");
  sub->add_flag("--no-specimen-cache", a->no_specimen_cache,
                "build every run's specimen afresh, even where a sweep's members share their preparation");
  sub->add_option("--specimen", a->specimen,
                  "start from a prepared specimen FILE written by --save-specimen (its preparation's settings and "
                  "stages must be this run's; it may come from another build): the stages before the loading are "
                  "not run")
      ->check(CLI::ExistingFile);
  sub->add_option("--save-specimen", a->save_specimen,
                  "write the prepared specimen (the state after the stages before the loading) to FILE, for "
                  "--specimen");
  sub->add_option("--jobs", a->jobs,
                  "sweep members run this many at a time, each in a process of its own with --threads / jobs "
                  "threads (default 1: one after the other with all threads); the results do not depend on it")
      ->check(CLI::PositiveNumber);
  // A worker of a --jobs sweep (started by the runner, not by hand): runs member K of the sweep into --out.
  sub->add_option("--sweep-member", a->sweep_member)->group("")->check(CLI::NonNegativeNumber);
  return [a, &common]() { return naming_file(a->pipeline, [&] {
    if (!a->no_report) check_report_sections(a->pipeline);  // a typo in report: fails now, not after the run
    PluginRegistry reg(common.plugin_dirs());
    RunOptions opt;
    opt.out_dir = a->out;
    opt.threads = a->threads;
    opt.quiet = a->quiet;
    opt.snapshots = !a->no_snapshots;
    opt.resume = a->resume;
    opt.checkpoint_interval = a->checkpoint_interval;
    opt.specimen_cache = a->specimen_cache;
    opt.share_specimens = !a->no_specimen_cache;
    opt.specimen = a->specimen;
    opt.save_specimen = a->save_specimen;
    opt.jobs = a->jobs;
    opt.sweep_member = a->sweep_member;
    if (a->jobs > 1) {  // the workers: this executable, finding the same plugins
      std::error_code ec;
      const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
      if (ec) throw Error(fmt::format("--jobs: cannot find this program's own path (/proc/self/exe): {}", ec.message()));
      opt.worker_command = {self.string()};
      for (const auto& dir : common.plugin_path) opt.worker_command.insert(opt.worker_command.end(), {"--plugin-path", dir});
    }
    const RunSummary r = run_pipeline_file(a->pipeline, reg, a->overrides(), opt);
    if (ranks::rank() != 0 || a->sweep_member >= 0) return 0;
    fmt::print("run finished in {:.1f} s: {}\n", r.wall_s, r.out_dir.string());
    if (!a->no_report) {
      try {
        write_report(r.out_dir);
        fmt::print("report: {}\n", (r.out_dir / "report" / "index.html").string());
      } catch (const Error& e) {
        fmt::print(stderr, "creepdem: error: the run finished but its report failed: {}\n"
                           "  (fix it, then: creepdem report {})\n", e.what(), r.out_dir.string());
        return 2;
      }
    }
    return 0;
  }); };
}

std::function<int()> add_validate_command(CLI::App& app, const Common& common) {
  auto a = std::make_shared<RunArgs>();
  auto* sub = app.add_subcommand("validate", "check a pipeline file without running it");
  sub->add_option("pipeline", a->pipeline, "pipeline YAML file")->required()->check(CLI::ExistingFile);
  sub->add_option("--set", a->sets, "override a value, as for run")->take_all();
  sub->add_option("--fidelity", a->fidelity, "quick | default | full")->check(CLI::IsMember({"quick", "default", "full"}));
  return [a, &common]() { return naming_file(a->pipeline, [&] {
    PluginRegistry reg(common.plugin_dirs());
    const Pipeline p = load_pipeline(a->pipeline, reg, a->overrides());
    size_t members = 1;
    for (const auto& m : sweep_members(p)) {
      Overrides all = a->overrides();
      all.insert(all.end(), m.begin(), m.end());
      (void)load_pipeline(a->pipeline, reg, all);
      ++members;
    }
    if (!p.studies.empty()) {
      for (const auto& s : p.studies) (void)load_pipeline(p.file.parent_path() / s, reg, a->overrides());
      check_report_sections(a->pipeline);
      fmt::print("{}: ok ({} studies)\n", a->pipeline, p.studies.size());
      return 0;
    }
    check_report_sections(a->pipeline);
    fmt::print("{}: ok ({} stages{})\n", a->pipeline, p.stages.size(),
               p.sweep.empty() ? "" : fmt::format(", {} sweep members", members - 1));
    return 0;
  }); };
}

}  // namespace creepdem::cli
