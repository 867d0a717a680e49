#include <creepdem/atomic_file.hpp>
#include <creepdem/checkpoint.hpp>
#include <creepdem/discrepancy.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/json.hpp>
#include <creepdem/output_hdf5.hpp>
#include <creepdem/output_vtk.hpp>
#include <creepdem/ranks.hpp>
#include <creepdem/runner.hpp>
#include <creepdem/stage_host.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <omp.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <fstream>
#include <sstream>
#include <string_view>
#include <sys/utsname.h>

#include "creepdem_git_commit.hpp"  // CREEPDEM_GIT_COMMIT, written at build time (cmake/git_commit.cmake)
#include "member_processes.hpp"

namespace creepdem {
namespace fs = std::filesystem;

namespace {
volatile int g_interrupt = 0;
extern "C" void on_signal(int) { g_interrupt = 1; }

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string hms(double s) {
  if (!(s >= 0) || s > 1e7) return "?";
  const int t = int(s + 0.5);
  return t >= 3600 ? fmt::format("{}h{:02d}m{:02d}s", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}m{:02d}s", t / 60, t % 60);
}

// Progress on a terminal: one line rewritten in place, at most 4 times a second.
struct ProgressLine {
  bool tty = isatty(STDERR_FILENO) != 0;
  bool quiet = false;
  Clock::time_point stage_start = Clock::now(), last = Clock::now() - std::chrono::seconds(1);
  std::string prefix;
  bool dirty = false;
  void update(double f, const std::string& what) {
    if (quiet || !tty) return;
    if (Clock::now() - last < std::chrono::milliseconds(250) && f < 1) return;
    last = Clock::now();
    const double el = seconds_since(stage_start);
    const double eta = f > 1e-3 ? el * (1 - f) / f : -1;
    fmt::print(stderr, "\r\033[K{} {:5.1f}%  elapsed {}  left {}  {}", prefix, 100 * f, hms(el), hms(eta), what);
    dirty = true;
  }
  void end() {
    if (dirty) fmt::print(stderr, "\r\033[K");
    dirty = false;
  }
};

std::string summary_json(const Pipeline& p, const StageHost& host, const std::vector<std::pair<std::string, double>>& stage_times,
                         const std::vector<bool>& from_cache, const fs::path& specimen, double wall_s, int threads) {
  std::string s = "{\n";
  s += fmt::format("  \"pipeline\": {},\n  \"source\": {},\n  \"seed\": {},\n  \"temperature_c\": {},\n  \"fidelity\": {},\n",
                   json::escape(p.name), json::escape(p.file.string()), p.seed, json::number(p.temperature_c),
                   json::escape(p.fidelity));
  s += "  \"results\": {";
  for (size_t k = 0; k < host.results.size(); ++k) {
    const auto& [key, v] = host.results[k];
    s += fmt::format("{}\n    {}: {}", k ? "," : "", json::escape(key),
                     std::holds_alternative<double>(v) ? json::number(std::get<double>(v))
                                                       : json::escape(std::get<std::string>(v)));
  }
  s += "\n  },\n  \"stages\": [";
  for (size_t k = 0; k < p.stages.size(); ++k)
    s += fmt::format("{}\n    {{\"name\": {}, \"plugin\": {}, \"version\": {}, \"wall_s\": {}{}}}", k ? "," : "",
                     json::escape(p.stages[k].name), json::escape(p.stages[k].plugin),
                     json::escape(p.stages[k].loaded->info().version),
                     json::number(k < stage_times.size() ? stage_times[k].second : 0),
                     k < from_cache.size() && from_cache[k]
                         ? (specimen.empty() ? std::string(", \"from_specimen_cache\": true")
                                             : ", \"from_specimen\": " + json::escape(specimen.string()))
                         : std::string());
  s += "\n  ],\n";
  s += fmt::format("  \"specimen\": {{\"particles\": {}, \"clumps\": {}, \"contacts\": {}, \"mass_scale\": {}}},\n",
                   host.world.particles.size(), host.world.clumps.size(), host.world.active_contacts(),
                   json::number(host.world.settings.mass_scale));
  s += fmt::format("  \"provenance\": {{\"creepdem_commit\": {}, \"machine\": {}, \"threads\": {}, \"wall_s\": {}}}\n",
                   json::escape(build_commit()), json::escape(machine_text()), threads, json::number(wall_s));
  return s + "}\n";
}

std::string curves_csv(const std::vector<CurveRow>& rows, const std::string& prefix = "") {
  std::string s = "curve,time_s,stress_mpa,temperature_c,strain\n";
  for (const auto& r : rows)
    s += fmt::format("{}{},{:.9g},{:.9g},{:.9g},{:.9g}\n", prefix, r.curve, r.time_s, r.stress_mpa, r.temperature_c,
                     r.strain);
  return s;
}

struct SingleResult {
  std::vector<CurveRow> curves;
  std::string summary;
};

// The specimen cache (RunOptions::specimen_cache): one checkpoint per stage prefix, named by a hash of the
// prefix's key and holding the key itself, which is compared on reading (a hash collision or a file of another
// build is never used). The build's commit is part of the key: a cache kept between runs of different code
// is not shared. The thread count is not: the stages before the loading compute the same numbers at any thread
// count (forces.cpp), so a specimen prepared by a run of one thread serves a run of two.
std::string specimen_key(const Pipeline& p, size_t last_stage) {
  return stage_prefix_key(p, last_stage) + "creepdem_commit: " + build_commit() + "\n";
}
fs::path specimen_file(const fs::path& cache, const std::string& key) {
  uint64_t h = 1469598103934665603ULL;  // FNV-1a: the same name on every machine and build
  for (const unsigned char c : key) h = (h ^ c) * 1099511628211ULL;
  return cache / fmt::format("{:016x}.h5", h);
}
// The stages whose results may be shared: those before the loading (the creep test and what follows differ
// between sweep members, and their states are large).
size_t shareable_stages(const Pipeline& p) {
  size_t n = 0;
  while (n + 1 < p.stages.size() && p.stages[n].plugin != "loading") ++n;
  return n;
}

// The names of the first `n` stages, for the log ("gradation, clumps, ...").
std::string first_stage_names(const Pipeline& p, size_t n) {
  std::string names;
  for (size_t j = 0; j < n; ++j) names += (j ? ", " : "") + p.stages[j].name;
  return names;
}

// The specimen key's line that names the build, which a prepared specimen given by the user may differ in.
constexpr std::string_view kCommitLine = "creepdem_commit: ";
std::string without_commit(const std::string& key) {
  const size_t at = key.rfind(kCommitLine);
  return at == std::string::npos ? key : key.substr(0, at);
}

// The first line in which two keys differ, quoted from both, for an error message.
std::string first_difference(const std::string& theirs, const std::string& ours) {
  std::istringstream a(theirs), b(ours);
  std::string la, lb;
  for (int line = 1;; ++line) {
    const bool more_a = bool(std::getline(a, la)), more_b = bool(std::getline(b, lb));
    if (!more_a && !more_b) return "no difference found";
    if (!more_a || !more_b || la != lb)
      return fmt::format("line {} of their record is '{}', this run's '{}'", line, more_a ? la : "(end)",
                         more_b ? lb : "(end)");
  }
}

// Restores the prepared specimen `file` (--specimen) into `host`: the number of stages it stands for. Its record
// of the settings and stages must be this run's for some prefix of the stages before the loading.
size_t take_prepared_specimen(const fs::path& file, const Pipeline& p, StageHost& host,
                              std::vector<std::pair<std::string, double>>& stage_times, std::string& prepared_by) {
  const std::string key = checkpoint_pipeline(file);
  const size_t shareable = shareable_stages(p);
  if (shareable == 0)
    throw Error(fmt::format("--specimen {}: pipeline {} has no stages before its loading for a specimen to stand for",
                            file.string(), p.file.string()));
  for (size_t k = shareable; k-- > 0;) {
    if (without_commit(key) != stage_prefix_key(p, k)) continue;
    const CheckpointMeta m = read_checkpoint(file, host, key);
    stage_times = m.stage_times;
    const size_t at = key.rfind(kCommitLine);
    prepared_by = at == std::string::npos ? "unknown" : key.substr(at + kCommitLine.size());
    while (!prepared_by.empty() && prepared_by.back() == '\n') prepared_by.pop_back();
    return m.stages_done;
  }
  throw Error(fmt::format("--specimen {}: prepared with other settings or stages than this run of {} ({}); prepare "
                          "one with this pipeline and --save-specimen",
                          file.string(), p.file.string(),
                          first_difference(without_commit(key), stage_prefix_key(p, shareable - 1))));
}

SingleResult run_single(const Pipeline& p, const PluginRegistry& registry, const fs::path& out, const RunOptions& opt) {
  ensure_writable_dir(out);
  const auto t0 = Clock::now();
  const int threads = opt.threads > 0 ? opt.threads : omp_get_max_threads();
  omp_set_num_threads(threads);
  StageHost host(registry, p.seed, p.temperature_c, out);
  if (p.quasi_static_spin_tie) host.quasi_static_options.spin_regularisation = *p.quasi_static_spin_tie;
  host.interrupt_flag = &g_interrupt;
  std::string log_text;
  auto log = [&](const std::string& line) {
    const std::string stamped = fmt::format("[{:8.2f} s] {}", seconds_since(t0), line);
    log_text += stamped + "\n";
  };
  ProgressLine progress;
  progress.quiet = opt.quiet;
  // A long stage also leaves its progress in the log, at most once a minute, for runs without a terminal; the
  // log file on disk is brought up to date then too, so `tail OUT/log.txt` follows a run in the background.
  auto last_logged_progress = Clock::now();
  host.on_progress = [&](double f, const std::string& what) {
    progress.update(f, what);
    if (seconds_since(last_logged_progress) >= 60) {
      last_logged_progress = Clock::now();
      log(fmt::format("{:.1f}% {}", 100 * f, what));
      write_text_atomic((out / "log.txt").string(), log_text);
    }
  };
  host.on_log = [&](const std::string& line) { log(line); };
  log(fmt::format("pipeline {} ({}), seed {}, {} C, fidelity {}, {} threads", p.name, p.file.string(), p.seed,
                  p.temperature_c, p.fidelity, threads));
  std::vector<std::pair<std::string, double>> stage_times;
  // Checkpoint after every stage; --resume continues after the last stage it holds (checkpoint.hpp).
  const fs::path checkpoint = out / "checkpoint.h5";
  const std::string resolved = resolved_yaml(p);
  size_t first_stage = 0;
  if (opt.resume && fs::exists(checkpoint)) {
    const CheckpointMeta m = read_checkpoint(checkpoint, host, resolved);
    first_stage = m.stages_done;
    log_text = m.log_text;
    stage_times = m.stage_times;
    log(fmt::format("resumed from {} after stage {} of {}", checkpoint.string(), first_stage, p.stages.size()));
    if (!opt.quiet)
      fmt::print(stderr, "resuming {} after stage {} of {}\n", out.string(), first_stage, p.stages.size());
  }
  // A prepared specimen from the cache: the longest prefix of this run's stages that an earlier run of the
  // same job has built (bit-identical to building it again: each stage has its own random stream).
  const bool sharing = opt.share_specimens && !opt.specimen_cache.empty();
  std::vector<std::string> keys;  // keys[k]: the specimen key after stage k, for the stages that may be shared
  if (sharing)
    for (size_t k = 0; k < shareable_stages(p); ++k) keys.push_back(specimen_key(p, k));
  std::vector<bool> from_cache(p.stages.size(), false);
  if (!opt.specimen.empty() && first_stage == 0) {
    std::string prepared_by;
    first_stage = take_prepared_specimen(opt.specimen, p, host, stage_times, prepared_by);
    std::fill(from_cache.begin(), from_cache.begin() + long(first_stage), true);
    log(fmt::format("stages {} taken from the prepared specimen {} (built by creepdem {}{}); their wall times below "
                    "are that run's",
                    first_stage_names(p, first_stage), opt.specimen.string(), prepared_by,
                    prepared_by == build_commit() ? "" : fmt::format(", this is {}", build_commit())));
  }
  if (sharing && first_stage == 0) {
    for (size_t k = keys.size(); k-- > 0;) {
      const std::string& key = keys[k];
      const fs::path file = specimen_file(opt.specimen_cache, key);
      if (!fs::exists(file)) continue;
      CheckpointMeta m;
      try {
        m = read_checkpoint(file, host, key);
      } catch (const Error& e) {  // a kept cache of another build of the same commit (uncommitted changes)
        throw Error(fmt::format("{} (a specimen cache entry: delete {} or run with --no-specimen-cache)", e.what(),
                                opt.specimen_cache.string()));
      }
      first_stage = m.stages_done;
      stage_times = m.stage_times;
      std::fill(from_cache.begin(), from_cache.begin() + long(first_stage), true);
      log(fmt::format("stages {} taken from the specimen cache ({}): built by an earlier run of this job with the "
                      "same seed, settings and stage parameters; their wall times below are that run's",
                      first_stage_names(p, first_stage), file.string()));
      break;
    }
  }
  // Inside a stage: at its safe points, at most every checkpoint_interval seconds; stages_done = the stage
  // under way, which a resumed run starts again and which then continues from its blackboard state.
  size_t current_stage = first_stage;
  auto last_checkpoint = Clock::now();
  host.on_checkpoint = [&] {
    if (!opt.checkpoints || seconds_since(last_checkpoint) < opt.checkpoint_interval) return;
    write_checkpoint(checkpoint, host, CheckpointMeta{current_stage, resolved, log_text, stage_times});
    last_checkpoint = Clock::now();
  };
  // --save-specimen: the state once the stages before the loading are done, with their record (specimen_key).
  const size_t prepared = shareable_stages(p);
  const auto save_specimen = [&] {
    if (opt.save_specimen.empty() || prepared == 0) return;
    write_checkpoint(opt.save_specimen, host, CheckpointMeta{prepared, specimen_key(p, prepared - 1), "", stage_times});
    log(fmt::format("prepared specimen written to {}", opt.save_specimen.string()));
  };
  if (!opt.save_specimen.empty() && prepared == 0)
    throw Error(fmt::format("--save-specimen: pipeline {} has no stages before its loading to save",
                            p.file.string()));
  if (!opt.save_specimen.empty()) {  // found out now, not after the preparation's minutes
    const fs::path dir = opt.save_specimen.parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
      throw Error(fmt::format("--save-specimen {}: no folder {} to write it in", opt.save_specimen.string(),
                              dir.string()));
  }
  if (first_stage == prepared) save_specimen();
  if (!opt.save_specimen.empty() && first_stage > prepared)
    log(fmt::format("--save-specimen {}: not written, this run resumed after its preparation",
                    opt.save_specimen.string()));
  for (size_t k = first_stage; k < p.stages.size(); ++k) {
    current_stage = k;
    const auto& st = p.stages[k];
    // Each stage draws from its own stream: adding a stage does not change the others' random numbers.
    host.reseed(p.seed * 1000003ULL + k * 7919ULL + 1);
    progress.prefix = fmt::format("[{}/{} {}]", k + 1, p.stages.size(), st.name);
    progress.stage_start = Clock::now();
    if (!opt.quiet) fmt::print(stderr, "{} ...\n", progress.prefix);
    const auto ts = Clock::now();
    log(fmt::format("stage {} ({} {}) starts", st.name, st.plugin, st.loaded->info().version));
    write_text_atomic((out / "log.txt").string(), log_text);
    try {
      host.run_stage(*st.loaded, st.params, fmt::format("{}:{}: stage '{}'", p.file.string(), st.line, st.name));
    } catch (...) {
      progress.end();
      write_text_atomic((out / "log.txt").string(), log_text);
      throw;
    }
    progress.end();
    stage_times.emplace_back(st.name, seconds_since(ts));
    log(fmt::format("stage {} done in {:.2f} s ({} particles, {} contacts)", st.name, stage_times.back().second,
                    host.world.particles.size(), host.world.active_contacts()));
    if (opt.checkpoints && k + 1 < p.stages.size()) {
      write_checkpoint(checkpoint, host, CheckpointMeta{k + 1, resolved, log_text, stage_times});
      last_checkpoint = Clock::now();
    }
    if (k + 1 == prepared) save_specimen();
    if (k < keys.size()) {
      const fs::path file = specimen_file(opt.specimen_cache, keys[k]);
      if (!fs::exists(file)) {
        ensure_writable_dir(opt.specimen_cache);
        write_checkpoint(file, host, CheckpointMeta{k + 1, keys[k], "", stage_times});
      }
    }
  }
  const double wall = seconds_since(t0);

  // Results: HDF5 (time series + final snapshot), VTK, summary, curves, resolved pipeline, log.
  {
    ResultsFile h5((out / "results.h5").string());
    h5.set_run_attributes({{"pipeline", p.name}, {"source", p.file.string()}, {"seed", std::to_string(p.seed)},
                           {"fidelity", p.fidelity}, {"creepdem_commit", build_commit()}});
    const auto& ts = host.series;
    for (size_t c = 0; c < ts.names.size(); ++c)
      if (ts.names[c] != "time") h5.add_series(ts.names[c], ts.units[c]);
    // The file's first column is time; a recorded column named "time" is used as it, else the row index.
    int time_col = -1;
    for (size_t c = 0; c < ts.names.size(); ++c)
      if (ts.names[c] == "time") time_col = int(c);
    for (size_t r = 0; r < ts.rows.size(); ++r) {
      std::vector<double> row;
      row.push_back(time_col >= 0 ? ts.rows[r][time_col] : double(r));
      for (size_t c = 0; c < ts.names.size(); ++c)
        if (int(c) != time_col) row.push_back(ts.rows[r][c]);
      h5.append_row(row);
    }
    if (opt.snapshots) h5.write_snapshot(host.world);
    h5.close();
  }
  if (opt.snapshots) {
    fs::create_directories(out / "snapshots");
    write_particles_vtk((out / "snapshots" / "final_particles.vtu").string(), host.world);
    write_contacts_vtk((out / "snapshots" / "final_contacts.vtu").string(), host.world);
  }
  SingleResult result;
  result.curves = host.curves;
  result.summary = summary_json(p, host, stage_times, from_cache, opt.specimen, wall, threads);
  write_text_atomic((out / "curves.csv").string(), curves_csv(host.curves));
  write_text_atomic((out / "summary.json").string(), result.summary);
  write_text_atomic((out / "resolved.yaml").string(), resolved);
  log(fmt::format("done in {:.2f} s", seconds_since(t0)));
  write_text_atomic((out / "log.txt").string(), log_text);
  std::error_code ec;
  fs::remove(checkpoint, ec);  // the results are complete: nothing left to resume
  return result;
}

// The command line of a worker process that runs sweep member k (index k of `members`) into `dir`, with the
// job's overrides and options and its share of the threads; the specimen-cache entries it may share.
MemberProcess member_process(const fs::path& file, const Overrides& overrides, const RunOptions& opt,
                             const Pipeline& member, size_t k, size_t members, const fs::path& dir) {
  MemberProcess m;
  m.number = fmt::format("{}/{}", k + 1, members);
  m.folder = dir;
  const int threads = opt.threads > 0 ? opt.threads : omp_get_num_procs();
  const int member_threads = std::max(1, threads / opt.jobs);
  m.argv = opt.worker_command;
  for (const std::string& a : {std::string("run"), file.string(), std::string("--sweep-member"), std::to_string(k),
                               std::string("--out"), dir.string(), std::string("--threads"),
                               std::to_string(member_threads), std::string("--quiet"),
                               std::string("--no-report"), std::string("--checkpoint-interval"),
                               fmt::format("{}", opt.checkpoint_interval)})
    m.argv.push_back(a);
  if (!opt.snapshots) m.argv.push_back("--no-snapshots");
  if (opt.resume) m.argv.push_back("--resume");
  if (!opt.specimen.empty()) m.argv.push_back("--specimen"), m.argv.push_back(opt.specimen.string());
  // (With a prepared specimen the members build nothing to share, and none waits for another's.)
  const bool sharing = opt.share_specimens && !opt.specimen_cache.empty() && opt.specimen.empty();
  if (sharing) m.argv.push_back("--specimen-cache"), m.argv.push_back(opt.specimen_cache.string());
  else m.argv.push_back("--no-specimen-cache");
  for (const auto& [key, value] : overrides) m.argv.push_back("--set"), m.argv.push_back(key + "=" + value);
  if (sharing)
    for (size_t s = 0; s < shareable_stages(member); ++s)
      m.shared_specimens.push_back(specimen_file(opt.specimen_cache, specimen_key(member, s)));
  return m;
}

// The sweep's combined files, assembled from the member folders on disk: the same whether the members ran
// here, on other MPI ranks, or in an earlier interrupted run. Timing and machine details stay in the members'
// own summaries so the sweep summary is identical between a serial and a parallel run.
void write_sweep_outputs(const Pipeline& p, const std::vector<Overrides>& members, const std::vector<std::string>& labels,
                         const fs::path& out) {
  std::string combined = "curve,time_s,stress_mpa,temperature_c,strain\n";
  nlohmann::json sweep;
  sweep["pipeline"] = p.name;
  sweep["members"] = nlohmann::json::array();
  for (size_t k = 0; k < members.size(); ++k) {
    const fs::path dir = out / labels[k];
    std::ifstream csv(dir / "curves.csv");
    std::string line;
    std::getline(csv, line);  // header
    while (std::getline(csv, line))
      if (!line.empty()) combined += labels[k] + "/" + line + "\n";
    std::ifstream js(dir / "summary.json");
    nlohmann::json member;
    try {
      member = nlohmann::json::parse(js);
    } catch (const std::exception& e) {
      throw Error(fmt::format("{}: unreadable member summary: {}", (dir / "summary.json").string(), e.what()));
    }
    member.erase("provenance");
    for (auto& st : member["stages"]) st.erase("wall_s"), st.erase("from_specimen_cache");
    nlohmann::json entry;
    entry["member"] = labels[k];
    entry["overrides"] = nlohmann::json::object();
    for (const auto& [key, v] : members[k]) entry["overrides"][key] = v;
    entry["summary"] = member;
    sweep["members"].push_back(entry);
  }
  write_text_atomic((out / "curves.csv").string(), combined);
  write_text_atomic((out / "sweep_summary.json").string(), sweep.dump(2) + "\n");
  write_text_atomic((out / "resolved.yaml").string(), resolved_yaml(p));
}

}  // namespace

volatile int* interrupt_flag() { return &g_interrupt; }

std::string build_commit() { return CREEPDEM_GIT_COMMIT; }

std::string machine_text() {
  utsname u{};
  uname(&u);
  std::string cpu;
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  return fmt::format("{} {} {}, {} hardware threads, {}", u.sysname, u.release, u.machine,
                     std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)), cpu.empty() ? "unknown CPU" : cpu);
}

void ensure_writable_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("output folder {} cannot be created: {}", dir.string(), ec.message()));
  if (access(dir.c_str(), W_OK) != 0)
    throw Error(fmt::format("output folder {} is not writable: {}", dir.string(), std::strerror(errno)));
}

RunSummary run_pipeline_file(const fs::path& file, const PluginRegistry& registry, const Overrides& overrides,
                             const RunOptions& options) {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  const auto t0 = Clock::now();
  const Pipeline p = load_pipeline(file, registry, overrides);
  RunSummary rs;
  rs.out_dir = options.out_dir.empty() ? fs::path("results") / p.name : options.out_dir;
  // A job of several runs (a list of studies, a sweep, the discrepancy loop's DEM runs) shares its prepared
  // specimens through a cache of its own, removed once it succeeds.
  const bool several_runs = !p.studies.empty() || !p.sweep.empty() || p.discrepancy.present;
  // A prepared specimen serves a single run or every member of a sweep (which must all prepare it alike: each
  // member's record is checked); it is written by a single run only.
  if (several_runs && !options.save_specimen.empty())
    throw Error(fmt::format("{}: --save-specimen serves a single run, and this pipeline runs several ({}); their "
                            "preparation is shared through a specimen cache (--specimen-cache)",
                            file.string(),
                            !p.studies.empty() ? "a list of studies"
                                               : (!p.sweep.empty() ? "a sweep" : "the discrepancy loop")));
  if ((!p.studies.empty() || p.discrepancy.present) && !options.specimen.empty())
    throw Error(fmt::format("{}: --specimen serves a single run or the members of a sweep, and this pipeline runs "
                            "{}, whose runs prepare specimens of their own",
                            file.string(), !p.studies.empty() ? "a list of studies" : "the discrepancy loop"));
  if (options.share_specimens && options.specimen_cache.empty() && several_runs) {
    RunOptions with_cache = options;
    with_cache.specimen_cache = rs.out_dir / "specimen_cache";
    RunSummary r = run_pipeline_file(file, registry, overrides, with_cache);
    ranks::barrier();
    std::error_code ec;
    if (ranks::rank() == 0) fs::remove_all(with_cache.specimen_cache, ec);
    return r;
  }

  if (!p.studies.empty()) {  // a pipeline of pipelines
    ensure_writable_dir(rs.out_dir);
    Overrides inherited;
    for (const auto& [k, v] : overrides)
      if (k.rfind("settings.", 0) == 0) inherited.emplace_back(k, v);
    if (std::none_of(inherited.begin(), inherited.end(), [](const auto& kv) { return kv.first == "settings.fidelity"; }))
      inherited.emplace_back("settings.fidelity", p.fidelity);
    std::string index = "{\n  \"pipeline\": " + json::escape(p.name) + ",\n  \"studies\": [";
    for (size_t k = 0; k < p.studies.size(); ++k) {
      const fs::path sub = file.parent_path() / p.studies[k];
      if (!options.quiet) fmt::print(stderr, "== study {}/{}: {}\n", k + 1, p.studies.size(), sub.string());
      RunOptions o = options;
      o.out_dir = rs.out_dir / sub.stem();
      const RunSummary r = run_pipeline_file(sub, registry, inherited, o);
      index += fmt::format("{}\n    {{\"study\": {}, \"folder\": {}, \"wall_s\": {}}}", k ? "," : "",
                           json::escape(sub.stem().string()), json::escape(sub.stem().string()), json::number(r.wall_s));
      rs.members += r.members;
    }
    rs.wall_s = seconds_since(t0);
    index += fmt::format("\n  ],\n  \"wall_s\": {}\n}}\n", json::number(rs.wall_s));
    write_text_atomic((rs.out_dir / "summary.json").string(), index);
    write_text_atomic((rs.out_dir / "resolved.yaml").string(), resolved_yaml(p));
    return rs;
  }

  if (p.discrepancy.present) {  // model criticism on the DEM (discrepancy.hpp)
    if (ranks::rank() == 0) run_discrepancy(p, registry, options, rs.out_dir);
    ranks::barrier();
    rs.wall_s = seconds_since(t0);
    return rs;
  }

  const auto members = sweep_members(p);
  if (members.empty()) {  // one run: rank 0 does it, other ranks (if any) wait
    if (ranks::rank() == 0) run_single(p, registry, rs.out_dir, options);
    ranks::barrier();
    rs.wall_s = seconds_since(t0);
    return rs;
  }
  // Validate every member before running any (a bad value fails now, not after hours).
  std::vector<Pipeline> loaded;
  for (const auto& m : members) {
    Overrides all = overrides;
    all.insert(all.end(), m.begin(), m.end());
    loaded.push_back(load_pipeline(file, registry, all));
  }
  ensure_writable_dir(rs.out_dir);
  std::vector<std::string> labels;
  for (size_t k = 0; k < members.size(); ++k) labels.push_back(fmt::format("{:03d}_{}", k + 1, member_label(members[k])));
  if (options.sweep_member >= 0) {  // a worker of a parallel sweep (--jobs): its one member, into out_dir
    if (size_t(options.sweep_member) >= members.size())
      throw Error(fmt::format("--sweep-member {}: the sweep has {} members", options.sweep_member, members.size()));
    run_single(loaded[size_t(options.sweep_member)], registry, rs.out_dir, options);
    rs.wall_s = seconds_since(t0);
    return rs;
  }
  // Members are spread over MPI ranks round-robin, or run `jobs` at a time in worker processes; a member
  // whose folder already holds its results (an earlier, interrupted sweep of the same configuration) is not run
  // again.
  const int rank = ranks::rank(), nranks = ranks::size();
  const auto finished_earlier = [&](size_t k) {
    const fs::path dir = rs.out_dir / labels[k];
    if (!(fs::exists(dir / "summary.json") && fs::exists(dir / "curves.csv"))) return false;
    // Only this very member's results count: a folder of the same label from another configuration (another
    // fidelity or seed given to the whole job, say) is run again, not mixed into this job's results.
    std::ifstream in(dir / "resolved.yaml");
    std::stringstream there;
    there << in.rdbuf();
    if (there.str() != resolved_yaml(loaded[k])) {
      if (!options.quiet)
        fmt::print(stderr, "== sweep member {}/{}: {} (the results there are of another configuration: run again)\n",
                   k + 1, members.size(), labels[k]);
      return false;
    }
    if (!options.quiet) fmt::print(stderr, "== sweep member {}/{}: {} (finished earlier, kept)\n", k + 1, members.size(), labels[k]);
    return true;
  };
  std::string failure;
  const bool in_processes = options.jobs > 1 && nranks == 1 && !options.worker_command.empty();
  if (in_processes) {
    std::vector<MemberProcess> workers;
    for (size_t k = 0; k < members.size(); ++k)
      if (!finished_earlier(k)) workers.push_back(member_process(file, overrides, options, loaded[k], k, members.size(), rs.out_dir / labels[k]));
    failure = run_member_processes(workers, options.jobs, options.quiet, &g_interrupt);
  }
  for (size_t k = 0; !in_processes && k < members.size(); ++k) {
    if (int(k % size_t(nranks)) != rank) continue;
    const fs::path dir = rs.out_dir / labels[k];
    if (finished_earlier(k)) continue;
    if (!options.quiet)
      fmt::print(stderr, "== sweep member {}/{}: {}{}\n", k + 1, members.size(), labels[k],
                 nranks > 1 ? fmt::format(" (rank {})", rank) : "");
    try {
      run_single(loaded[k], registry, dir, options);
    } catch (const std::exception& e) {
      failure = fmt::format("sweep member {}: {}", labels[k], e.what());
      break;
    }
  }
  if (ranks::any(!failure.empty())) throw Error(failure.empty() ? "another rank's sweep member failed" : failure);
  ranks::barrier();
  rs.members = members.size();
  if (rank == 0) write_sweep_outputs(p, members, labels, rs.out_dir);
  ranks::barrier();
  rs.wall_s = seconds_since(t0);
  return rs;
}

}  // namespace creepdem
