// Runs a validated pipeline (or each member of its sweep) and writes the run folder:
// resolved.yaml, summary.json, curves.csv, results.h5, snapshots/*.vtu, log.txt — each written atomically.
#pragma once
#include <creepdem/pipeline.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace creepdem {

struct RunOptions {
  std::filesystem::path out_dir;  // empty: results/<pipeline name>
  int threads = 0;                // 0: OpenMP default
  bool quiet = false;             // no progress display
  bool snapshots = true;          // VTK/HDF5 snapshots at the end of the run
  bool report = true;             // write the report (when the report generator is available)
  bool checkpoints = true;        // write <out>/checkpoint.h5 after every stage (removed when the run ends)
  bool resume = false;            // continue from <out>/checkpoint.h5 when there is one
  double checkpoint_interval = 60;  // s of wall time between checkpoints inside a stage (its safe points)
  // Folder of prepared specimens shared between the runs of one job: the state after each stage before the
  // loading, keyed by stage_prefix_key, so that sweep members and studies with the same preparation (seed,
  // settings, preparation stages and parameters) build it once. Empty: a sweep or a list of studies makes
  // <out>/specimen_cache and removes it when it finishes; a single run shares nothing.
  std::filesystem::path specimen_cache;
  bool share_specimens = true;  // false: no specimen cache at all (--no-specimen-cache)
  // A prepared specimen to start from (--specimen: a single run, or each member of a sweep): the state after the stages
  // before the loading, as a run with save_specimen wrote it. Those stages are not run; the file's record of them
  // (settings, stages, parameters) must be this run's, whichever build prepared it (a specimen kept fixed while the
  // code changes: tests, or many load cases on one specimen). Empty: the stages run (or come from the cache).
  std::filesystem::path specimen;
  // Where a single run writes its prepared specimen (--save-specimen), once the stages before the loading are done.
  std::filesystem::path save_specimen;
  // Sweep members run `jobs` at a time, each in a worker process of its own with threads / jobs threads (at
  // least one); single runs and the rest of a job keep all threads. The workers are started as
  // worker_command (the creepdem executable and its global options) + `run FILE --sweep-member K ...`; with
  // no worker_command (a library caller) members run one after the other here.
  int jobs = 1;
  std::vector<std::string> worker_command;
  int sweep_member = -1;  // >= 0: this process is a worker: only sweep member K, into out_dir
};

struct RunSummary {
  std::filesystem::path out_dir;
  double wall_s = 0;
  size_t members = 1;
};

// Runs `pipeline_file` with `overrides`. For a sweep, one sub-folder per member plus sweep_summary.json and a
// combined curves.csv. For a pipeline of pipelines (`studies:`), one sub-folder per study.
RunSummary run_pipeline_file(const std::filesystem::path& pipeline_file, const PluginRegistry& registry,
                             const Overrides& overrides, const RunOptions& options);

// Checks that `dir` can be created and written; throws Error naming it otherwise.
void ensure_writable_dir(const std::filesystem::path& dir);

// The git commit the binary was built from ("unknown" outside a checkout).
std::string build_commit();

// This machine in one line (kernel, architecture, hardware threads, CPU model), for provenance.
std::string machine_text();

// The SIGINT/SIGTERM flag the runner installs; stages see it through host->interrupted.
volatile int* interrupt_flag();

}  // namespace creepdem
