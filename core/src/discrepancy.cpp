// The model-criticism loop on the DEM (discrepancy.hpp).
#include <creepdem/atomic_file.hpp>
#include <creepdem/diagnose.hpp>
#include <creepdem/discrepancy.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/json.hpp>
#include <creepdem/json_file.hpp>
#include <fmt/format.h>
#include <omp.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace creepdem {

namespace fs = std::filesystem;

CurveConditions conditions_of(const Curve& c, const std::string& file) {
  CurveConditions k;
  const double peak = *std::max_element(c.stress_mpa.begin(), c.stress_mpa.end());
  if (!(peak > 0))
    throw Error(fmt::format("{}: curve '{}' never has a positive stress_mpa: no creep test to simulate", file, c.name));
  // The load is the median stress of the rows near the peak: a servo's (or a load cell's) scatter leaves the
  // peak itself a little above the load held.
  std::vector<double> near;
  for (double s : c.stress_mpa)
    if (s >= 0.95 * peak) near.push_back(s);
  std::nth_element(near.begin(), near.begin() + near.size() / 2, near.end());
  k.stress_mpa = near[near.size() / 2];
  k.temperature_c = c.temperature_c.front();
  // The ramp ends at the first row at (nearly) the full load; the hold ends at the last row at half the load
  // or more (an unloading ramp goes on from there). The curve has such rows (its largest stress).
  size_t first_loaded = c.size(), last_loaded = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c.stress_mpa[i] >= 0.95 * peak) first_loaded = std::min(first_loaded, i);
    if (c.stress_mpa[i] >= 0.5 * peak) last_loaded = i;
  }
  const double t0 = c.time_s.front();
  k.ramp_s = std::max(1.0, c.time_s[first_loaded] - t0);
  k.hold_s = c.time_s[last_loaded] - t0;
  k.recovery_s = last_loaded + 1 < c.size() ? c.time_s.back() - c.time_s[last_loaded] : 0.0;
  return k;
}

Overrides conditions_overrides(const Curve& m, const CurveConditions& c) {
  return {
      {"settings.temperature_c", fmt::format("{}", c.temperature_c)},
      {"stages.loading.stress", fmt::format("{} MPa", c.stress_mpa)},
      {"stages.loading.ramp_time", fmt::format("{} s", c.ramp_s)},
      {"stages.loading.duration", fmt::format("{} s", std::max(c.hold_s - c.ramp_s, 1.0))},
      {"stages.loading.recovery", fmt::format("{} s", c.recovery_s)},
      {"stages.loading.curve", m.name},
  };
}

std::vector<Curve> simulate_measured(const std::vector<Curve>& measured, const std::string& measured_file,
                                     const std::vector<size_t>& which, const fs::path& pipeline,
                                     const PluginRegistry& registry, const Overrides& extra, const fs::path& out_dir,
                                     const RunOptions& options) {
  std::vector<Curve> simulated;
  for (size_t n = 0; n < which.size(); ++n) {
    const Curve& m = measured.at(which[n]);
    const CurveConditions k = conditions_of(m, measured_file);
    Overrides o = extra;
    const Overrides c = conditions_overrides(m, k);
    o.insert(o.end(), c.begin(), c.end());
    if (!options.quiet)
      fmt::print(stderr, "  simulating curve {}/{} '{}': {} C, {} MPa, hold {} s, recovery {} s\n", n + 1, which.size(),
                 m.name, k.temperature_c, k.stress_mpa, k.hold_s, k.recovery_s);
    RunOptions opt = options;
    opt.out_dir = out_dir / fmt::format("{:03d}", which[n] + 1);
    opt.quiet = true;
    opt.snapshots = false;
    opt.report = false;
    try {
      run_pipeline_file(pipeline, registry, o, opt);
    } catch (const Error& e) {
      throw Error(fmt::format("simulating measured curve '{}' with {}: {}", m.name, pipeline.string(), e.what()));
    }
    bool found = false;
    for (auto& s : read_curves(opt.out_dir / "curves.csv"))
      if (s.name == m.name) simulated.push_back(std::move(s)), found = true;
    if (!found)
      throw Error(fmt::format("{}: the run of {} wrote no curve named '{}' (its loading stage must be named "
                              "'loading' and write the curve named by its 'curve' parameter)",
                              (opt.out_dir / "curves.csv").string(), pipeline.string(), m.name));
  }
  return simulated;
}

std::vector<double> strain_at(const Curve& s, const std::vector<double>& times) {
  std::vector<double> out;
  out.reserve(times.size());
  for (double t : times) {
    const auto it = std::lower_bound(s.time_s.begin(), s.time_s.end(), t);
    if (it == s.time_s.begin()) out.push_back(s.strain.front());
    else if (it == s.time_s.end()) out.push_back(s.strain.back());
    else {
      const size_t i = size_t(it - s.time_s.begin());
      const double w = (t - s.time_s[i - 1]) / (s.time_s[i] - s.time_s[i - 1]);
      out.push_back((1 - w) * s.strain[i - 1] + w * s.strain[i]);
    }
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;

// Pooled over curves: sum of squares, sum of m s and s^2 (the least-squares scale), samples.
struct Misfit {
  double ss = 0, ms = 0, s2 = 0, m2 = 0;
  size_t n = 0;
  void add(const Curve& measured, const Curve& simulated) {
    const auto s = strain_at(simulated, measured.time_s);
    for (size_t i = 0; i < s.size(); ++i) {
      const double m = measured.strain[i];
      ss += (m - s[i]) * (m - s[i]), ms += m * s[i], s2 += s[i] * s[i], m2 += m * m;
    }
    n += s.size();
  }
  double rmse() const { return n ? std::sqrt(ss / double(n)) : NAN; }
  double relative() const { return m2 > 0 ? std::sqrt(ss / m2) : NAN; }
  // The factor on the simulated strains that fits the measured ones best (least squares through 0).
  double scale() const { return s2 > 0 ? ms / s2 : NAN; }
};

Misfit misfit(const std::vector<Curve>& measured, const std::vector<size_t>& which, const std::vector<Curve>& sim) {
  Misfit f;
  for (size_t n = 0; n < which.size(); ++n) f.add(measured[which[n]], sim[n]);
  return f;
}

// The extended pipeline as written: the edited base at the fidelity and seed its extension was calibrated for
// (another specimen needs its own calibration), under a header that says what was changed.
std::string finish_extended_yaml(YAML::Node root, const Pipeline& p, const fs::path& base, const std::string& what) {
  root["settings"]["fidelity"] = p.fidelity;
  root["settings"]["seed"] = p.seed;
  root["name"] = root["name"] ? root["name"].as<std::string>() + "_extended" : std::string("extended");
  YAML::Emitter e;
  e << root;
  return fmt::format("# {} with {}, calibrated by creepdem's discrepancy loop ({}), for\n"
                     "# this fidelity and seed: the calibration belongs to this specimen\n{}\n",
                     base.string(), what, p.file.string(), e.c_str());
}

YAML::Node base_stages(const YAML::Node& root, const fs::path& base) {
  YAML::Node stages = root["stages"];
  if (!stages || !stages.IsSequence())
    throw Error(fmt::format("{}: the base pipeline needs a 'stages' list (a DEM creep test)", base.string()));
  return stages;
}

// The base pipeline with a conversion_calibration stage (factor) right after its contact_assignment stage.
std::string extended_pipeline_yaml(const fs::path& base, double factor, const Pipeline& p) {
  YAML::Node root = YAML::LoadFile(base.string());
  YAML::Node out(YAML::NodeType::Sequence);
  bool inserted = false;
  for (const auto& s : base_stages(root, base)) {
    const std::string plugin = s["plugin"] ? s["plugin"].as<std::string>() : "";
    if (plugin == "conversion_calibration") {
      YAML::Node copy = YAML::Clone(s);
      copy["params"]["factor"] = factor;
      out.push_back(copy);
      inserted = true;
      continue;
    }
    out.push_back(s);
    if (plugin == "contact_assignment" && !inserted) {
      YAML::Node c;
      c["plugin"] = "conversion_calibration";
      c["params"]["factor"] = factor;
      out.push_back(c);
      inserted = true;
    }
  }
  if (!inserted)
    throw Error(fmt::format("{}: the base pipeline has no contact_assignment stage to calibrate the conversion of",
                            base.string()));
  root["stages"] = out;
  return finish_extended_yaml(root, p, base, "its Eq. 1 / Eq. 2 conversion scaled by one factor");
}

// The base pipeline with both mortar pairs on the Burger's extension `model` (its own parameters `law`, as
// key=value text): its contact_assignment stage's models and extra parameters.
std::string burgers_extension_yaml(const fs::path& base, const std::string& model, const std::string& law,
                                   const std::string& what, const Pipeline& p) {
  YAML::Node root = YAML::LoadFile(base.string());
  bool found = false;
  for (auto s : base_stages(root, base)) {
    if (!s["plugin"] || s["plugin"].as<std::string>() != "contact_assignment") continue;
    found = true;
    for (const char* pair : {"mortar_mortar", "aggregate_mortar"}) {
      const std::string key = std::string(pair) + "_model", extra = std::string(pair) + "_params";
      if (s["params"] && s["params"][key] && s["params"][key].as<std::string>() != "burgers")
        throw Error(fmt::format("{}: {} is '{}': the extension replaces 'burgers' by '{}' and cannot extend another "
                                "law",
                                base.string(), key, s["params"][key].as<std::string>(), model));
      const std::string before = s["params"] && s["params"][extra] ? s["params"][extra].as<std::string>() : "";
      s["params"][key] = model;
      s["params"][extra] = (before.empty() ? "" : before + ", ") + law;
    }
  }
  if (!found)
    throw Error(fmt::format("{}: the base pipeline has no contact_assignment stage whose contact laws to extend",
                            base.string()));
  return finish_extended_yaml(root, p, base, fmt::format("{} in its mortar contacts ({})", model, what));
}

// A curve's compliance late in its hold: the mean strain over the last fifth of the hold over the load.
double late_compliance(const Curve& cv, const CurveConditions& k) {
  const double t_end = cv.time_s.front() + k.hold_s, t_from = cv.time_s.front() + 0.8 * k.hold_s;
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; i < cv.size(); ++i)
    if (cv.time_s[i] >= t_from && cv.time_s[i] <= t_end) sum += cv.strain[i], ++n;
  return n ? sum / double(n) / k.stress_mpa : NAN;
}

// log(J(high stress) / J(low stress)) of the curves in `which` (the lowest and the highest load among them),
// each J its late_compliance: how the compliance grows with stress.
double log_compliance_ratio(const std::vector<Curve>& curves, const std::vector<size_t>& which,
                            const std::vector<CurveConditions>& k) {
  size_t lo = which.front(), hi = which.front();
  for (size_t c : which) {
    if (k[c].stress_mpa < k[lo].stress_mpa) lo = c;
    if (k[c].stress_mpa > k[hi].stress_mpa) hi = c;
  }
  return std::log(late_compliance(curves[hi], k[hi]) / late_compliance(curves[lo], k[lo]));
}

// Curves simulated for the measured curves `which` (in that order), placed at those indices among `count`.
std::vector<Curve> placed(const std::vector<Curve>& sim, const std::vector<size_t>& which, size_t count) {
  std::vector<Curve> out(count);
  for (size_t n = 0; n < which.size(); ++n) out[which[n]] = sim[n];
  return out;
}

std::vector<Curve> renamed(std::vector<Curve> curves, const std::string& suffix) {
  for (auto& c : curves) c.name += suffix;
  return curves;
}

}  // namespace

void run_discrepancy(const Pipeline& p, const PluginRegistry& registry, const RunOptions& options,
                     const fs::path& out) {
  const auto t0 = Clock::now();
  const auto& spec = p.discrepancy;
  ensure_writable_dir(out);
  std::string log_text;
  auto log = [&](const std::string& line) {
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    log_text += fmt::format("[{:8.2f} s] {}\n", s, line);
    if (!options.quiet) fmt::print(stderr, "discrepancy: {}\n", line);
  };
  const std::string mfile = spec.measured.string();
  const std::vector<Curve> measured = read_curves(spec.measured);
  std::vector<size_t> train, held, all;
  for (size_t k = 0; k < measured.size(); ++k) {
    all.push_back(k);
    const bool cal = std::find(spec.calibrate_on.begin(), spec.calibrate_on.end(), measured[k].name) !=
                     spec.calibrate_on.end();
    (cal ? train : held).push_back(k);
  }
  log(fmt::format("{} measured curves from {}: calibrate on {}, hold out {}", measured.size(), mfile, train.size(),
                  held.size()));
  const Overrides inherited = {{"settings.fidelity", p.fidelity}, {"settings.seed", std::to_string(p.seed)}};
  RunOptions sub = options;  // its specimen_cache (run_pipeline_file's) is shared by every DEM run of the loop
  size_t dem_runs = 0;

  // 1. The base DEM at every measured curve's conditions.
  log(fmt::format("base DEM: {} at fidelity {}, seed {}", spec.base.string(), p.fidelity, p.seed));
  const std::vector<Curve> base = simulate_measured(measured, mfile, all, spec.base, registry, inherited, out / "base", sub);
  dem_runs += all.size();
  write_curves(out / "base.csv", base);

  // 2. The diagnosis.
  const Diagnosis d = diagnose_curves(measured, base, {}, mfile, (out / "base.csv").string());
  write_diagnosis(d, out / "diagnosis");
  log(fmt::format("diagnosis: {} (confidence {:.3f}); macro extended model {}{}", d.cause, d.confidence,
                  d.extended.model, d.gain ? fmt::format(", held-out gain {:.3f}", *d.gain) : std::string()));

  auto pick = [](const std::vector<Curve>& curves, const std::vector<size_t>& which) {
    std::vector<Curve> picked;
    for (size_t k : which) picked.push_back(curves[k]);
    return picked;
  };
  const Misfit base_train = misfit(measured, train, pick(base, train));
  const Misfit base_held = misfit(measured, held, pick(base, held));

  // 3. and 4. The extension, calibrated by DEM runs on the calibration curves, then run on the held-out ones.
  std::string extension = "none", extension_note;
  double factor = NAN;  // the calibrated parameter: conversion factor, burgers_powerlaw's n or burgers_damage's rate
  double f_ref = NAN;   // the Burger's extension's reference force, N
  std::string parameter_name = "factor";
  // The calibrated parameter and what is left to match on the calibration curves, per calibration run: the
  // strain scale (micro_macro_scaling), or the statistic of the Burger's extension (NaN: the run failed).
  std::vector<std::pair<double, double>> iterations;
  std::vector<Curve> extended(measured.size());
  bool have_extended = false;
  Misfit ext_train, ext_held;
  // The calibrated extension: its best calibration runs kept, the pipeline written, the held-out curves run.
  const auto run_extended = [&](const std::vector<Curve>& best_train, const std::string& yaml,
                                const std::string& what) {
    for (size_t n = 0; n < train.size(); ++n) extended[train[n]] = best_train[n];
    write_text_atomic((out / "extended.yaml").string(), yaml);
    log(fmt::format("extended DEM on the {} held-out curves, {}", held.size(), what));
    std::vector<Curve> sim;
    try {
      sim = simulate_measured(measured, mfile, held, out / "extended.yaml", registry, inherited, out / "extended", sub);
    } catch (const Error& e) {  // e.g. a damaged specimen that ruptures at a held-out load: a result, not a crash
      dem_runs += held.size();
      extension_note = fmt::format("the extended DEM failed on the held-out curves: {}", e.what());
      return;
    }
    dem_runs += held.size();
    for (size_t n = 0; n < held.size(); ++n) extended[held[n]] = sim[n];
    ext_held = misfit(measured, held, sim);
    have_extended = true;
  };
  if (d.cause == "micro_macro_scaling") {
    extension = "conversion_calibration";
    const fs::path ext_file = out / "extended.yaml";
    write_text_atomic(ext_file.string(), extended_pipeline_yaml(spec.base, 1.0, p));
    // Strain goes as 1 / factor in a network of Burger's contacts; the aggregate's linear contacts and the
    // platens make it not quite so, hence a few secant steps on the calibration curves.
    double scale = base_train.scale();
    factor = 1.0 / scale;
    std::vector<Curve> best;
    double best_rmse = INFINITY, best_factor = factor;
    for (int it = 0; it < spec.iterations; ++it) {
      log(fmt::format("calibration run {}: conversion factor {:.6g} on {} curves", it + 1, factor, train.size()));
      Overrides o = inherited;
      o.emplace_back("stages.conversion_calibration.factor", fmt::format("{:.17g}", factor));
      auto sim = simulate_measured(measured, mfile, train, ext_file, registry, o,
                                   out / "calibration" / fmt::format("run{}", it + 1), sub);
      dem_runs += train.size();
      const Misfit f = misfit(measured, train, sim);
      scale = f.scale();
      iterations.emplace_back(factor, scale);
      log(fmt::format("  RMSE {:.4g} (base {:.4g}); strain scale left {:.5f}", f.rmse(), base_train.rmse(), scale));
      if (f.rmse() < best_rmse) best_rmse = f.rmse(), best_factor = factor, best = std::move(sim), ext_train = f;
      if (std::abs(scale - 1) <= spec.tolerance) break;
      factor /= scale;
    }
    factor = best_factor;
    run_extended(best, extended_pipeline_yaml(spec.base, factor, p), fmt::format("factor {:.6g}", factor));
  } else if (d.cause == "stress_nonlinearity" || d.cause == "tertiary_damage") {
    // A Burger's extension in both mortar contact pairs whose force scale is F_ref = sigma_ref L^2 (a contact's
    // share of the load at the geometric mean sigma_ref of the measured loads, L the mortar sphere size), and
    // one parameter found by DEM runs on the calibration curves:
    //   stress_nonlinearity: burgers_powerlaw, the exponent n of both dashpots (viscosities at F_ref), matched
    //     on how the compliance grows from the lowest to the highest calibration load (log ratio);
    //   tertiary_damage: burgers_damage (r = 2), its damage_rate A, matched on the late compliance (mean log
    //     ratio measured / simulated over the calibration curves).
    const bool powerlaw = d.cause == "stress_nonlinearity";
    extension = powerlaw ? "burgers_powerlaw" : "burgers_damage";
    parameter_name = powerlaw ? "n" : "damage_rate";
    std::vector<CurveConditions> k;
    double log_load = 0;
    for (const Curve& m : measured) k.push_back(conditions_of(m, mfile)), log_load += std::log(k.back().stress_mpa);
    const double sigma_ref = 1e6 * std::exp(log_load / double(measured.size()));
    const auto base_summary = read_json_file(out / "base" / fmt::format("{:03d}", 1) / "summary.json");
    const double L = base_summary["results"].value("mortar_diameter_m", NAN);
    double load_lo = INFINITY, load_hi = 0;
    for (size_t c : train) load_lo = std::min(load_lo, k[c].stress_mpa), load_hi = std::max(load_hi, k[c].stress_mpa);
    if (!(L > 0) || (powerlaw && load_hi <= load_lo * 1.05)) {
      extension_note = !(L > 0) ? "the base run reports no mortar_diameter_m: no reference force for " + extension
                                : "the calibration curves need two loads at least 5% apart to calibrate a stress exponent";
      extension = "none";
    } else {
      f_ref = sigma_ref * L * L;
      const auto law = [&](double x) {
        return powerlaw ? fmt::format("F_ref={:.17g}, n_m={:.17g}, n_k={:.17g}", f_ref, x, x)
                        : fmt::format("F_ref={:.17g}, damage_rate={:.17g}, r=2", f_ref, x);
      };
      const auto yaml = [&](double x) {
        return burgers_extension_yaml(spec.base, extension, law(x), fmt::format("F_ref = {:.4g} N", f_ref), p);
      };
      // What is left to match (> 0: the simulation creeps too little).
      const auto statistic = [&](const std::vector<Curve>& curves) {
        if (powerlaw) return log_compliance_ratio(curves, train, k);
        double sum = 0;
        for (size_t c : train) sum += std::log(late_compliance(curves[c], k[c]));
        return sum / double(train.size());
      };
      const double target = statistic(measured);
      const auto left = [&](const std::vector<Curve>& sim) {
        return target - statistic(placed(sim, train, measured.size()));
      };
      const double g_base = left(pick(base, train));
      // First guesses from the diagnosis: the measured d ln J / d ln stress beyond the base DEM's, all of it on
      // the dashpots (J ~ stress^(n - 1) where viscous flow dominates); for damage, the late compliance's excess
      // as the damage at the end of the hold at F = F_ref (D ~ A t).
      const auto stat = [&](const std::string& key) {
        for (const auto& st : d.statistics)
          if (st.key == key) return st.value;
        return 0.0;
      };
      double hold = 0;
      for (size_t c : train) hold = std::max(hold, k[c].hold_s);
      const double x_base = powerlaw ? 1.0 : 0.0, x_max = powerlaw ? 10.0 : INFINITY;
      const double x1 = powerlaw ? std::clamp(1 + stat("stress_exponent") - stat("stress_exponent_simulated"), 1.1, 10.0)
                                 : std::max(g_base, 0.01) / std::max(hold, 1.0);
      const fs::path ext_file = out / "extended.yaml";
      // Secant steps between the last two runs, kept inside the bracket of a run that creeps too little and one
      // that creeps too much or fails (a damaged specimen may rupture): bisection when a step leaves it.
      double lo = x_base, g_lo = g_base, hi = x_max, x = x1, x_prev = x_base, g_prev = g_base;
      std::vector<Curve> best;
      double best_rmse = INFINITY, best_x = x_base;
      for (int it = 0; it < spec.iterations; ++it) {
        log(fmt::format("calibration run {}: {} {} = {:.6g}, F_ref = {:.4g} N on {} curves", it + 1, extension,
                        parameter_name, x, f_ref, train.size()));
        write_text_atomic(ext_file.string(), yaml(x));
        std::vector<Curve> sim;
        try {
          sim = simulate_measured(measured, mfile, train, ext_file, registry, inherited,
                                  out / "calibration" / fmt::format("run{}", it + 1), sub);
        } catch (const Error& e) {
          dem_runs += train.size();
          log(fmt::format("  the run failed ({}): {} = {:.6g} is too far", e.what(), parameter_name, x));
          iterations.emplace_back(x, NAN);
          hi = x;
          x = std::isfinite(lo) && lo > 0 ? std::sqrt(lo * hi) : 0.5 * (lo + hi);
          continue;
        }
        dem_runs += train.size();
        const Misfit f = misfit(measured, train, sim);
        const double g = left(sim);
        iterations.emplace_back(x, g);
        log(fmt::format("  RMSE {:.4g} (base {:.4g}); left to match {:.5f}", f.rmse(), base_train.rmse(), g));
        if (f.rmse() < best_rmse) best_rmse = f.rmse(), best_x = x, best = std::move(sim), ext_train = f;
        if (std::abs(g) <= spec.tolerance || g == g_prev) break;
        if ((g > 0) == (g_lo > 0)) lo = x, g_lo = g;
        else hi = x;
        double next = x - g * (x - x_prev) / (g - g_prev);
        if (!(next > std::min(lo, hi) && next < std::max(lo, hi)))
          next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2 * x;
        x_prev = x, g_prev = g, x = next;
      }
      if (best.empty()) {
        extension_note = fmt::format("every calibration run of {} failed", extension);
      } else {
        factor = best_x;
        run_extended(best, yaml(best_x), fmt::format("{} = {:.6g}", parameter_name, best_x));
      }
    }
  } else if (d.cause == "none") {
    extension_note = "the base DEM agrees with the measurement within its noise: nothing to extend, no gain claimed";
  } else {
    extension_note = fmt::format(
        "the DEM calibration of the {} extension is not implemented in this loop yet (it is for "
        "micro_macro_scaling, stress_nonlinearity and tertiary_damage); the diagnosis's macro model "
        "({}) is what is reported",
        d.cause, d.extended.model);
  }
  if (!extension_note.empty()) log(extension_note);
  const double gain = have_extended && held.size() ? 1 - ext_held.rmse() / base_held.rmse() : NAN;
  if (have_extended)
    log(fmt::format("held-out RMSE: base {:.4g}, extended {:.4g}: gain {:.3f}", base_held.rmse(), ext_held.rmse(), gain));

  // 5. The run folder: curves, summary, log; the report reads them as any run's.
  std::vector<Curve> rows = renamed(measured, "_measured");
  for (auto& c : renamed(base, "_base")) rows.push_back(std::move(c));
  if (have_extended)
    for (auto& c : renamed(extended, "_extended")) rows.push_back(std::move(c));
  write_curves(out / "curves.csv", rows);

  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  std::vector<std::pair<std::string, std::string>> r;  // key, JSON value
  auto num = [&](const std::string& k, double v) { r.emplace_back(k, json::number(v)); };
  auto txt = [&](const std::string& k, const std::string& v) { r.emplace_back(k, json::escape(v)); };
  txt("discrepancy_cause", d.cause);
  num("discrepancy_confidence", d.confidence);
  txt("extension", extension);
  if (!extension_note.empty()) txt("extension_note", extension_note);
  num("curves_measured", double(measured.size()));
  num("curves_calibration", double(train.size()));
  num("curves_heldout", double(held.size()));
  num("base_rmse_calibration", base_train.rmse());
  num("base_rmse_heldout", base_held.rmse());
  num("base_rmse_relative_heldout", base_held.relative());
  if (have_extended) {
    num(extension == "burgers_powerlaw"  ? "powerlaw_exponent"
        : extension == "burgers_damage"  ? "damage_rate_per_s"
                                         : "conversion_factor",
        factor);
    if (std::isfinite(f_ref)) num("reference_force_n", f_ref);
    num("calibration_runs", double(iterations.size()));
    num("extended_rmse_calibration", ext_train.rmse());
    num("extended_rmse_heldout", ext_held.rmse());
    num("extended_rmse_relative_heldout", ext_held.relative());
    num("gain_heldout", gain);
  }
  if (d.gain) num("macro_gain_heldout", *d.gain);
  num("macro_rmse_heldout", d.extended.rmse_heldout);
  num("noise_abs", d.noise.abs);
  num("noise_rel", d.noise.rel);
  num("dem_runs", double(dem_runs));
  std::string s = "{\n";
  s += fmt::format("  \"pipeline\": {},\n  \"source\": {},\n  \"seed\": {},\n  \"temperature_c\": {},\n  \"fidelity\": {},\n",
                   json::escape(p.name), json::escape(p.file.string()), p.seed, json::number(p.temperature_c),
                   json::escape(p.fidelity));
  s += "  \"results\": {";
  for (size_t k = 0; k < r.size(); ++k) s += fmt::format("{}\n    {}: {}", k ? "," : "", json::escape(r[k].first), r[k].second);
  s += "\n  },\n  \"calibration\": [";
  for (size_t k = 0; k < iterations.size(); ++k)
    s += fmt::format("{}\n    {{{}: {}, {}: {}}}", k ? "," : "", json::escape(parameter_name),
                     json::number(iterations[k].first),
                     json::escape(extension == "conversion_calibration" ? "strain_scale_left" : "left_to_match"),
                     json::number(iterations[k].second));
  s += "\n  ],\n  \"stages\": [],\n";
  s += fmt::format("  \"provenance\": {{\"creepdem_commit\": {}, \"machine\": {}, \"threads\": {}, \"wall_s\": {}}}\n}}\n",
                   json::escape(build_commit()), json::escape(machine_text()),
                   options.threads > 0 ? options.threads : omp_get_max_threads(), json::number(wall));
  write_text_atomic((out / "summary.json").string(), s);
  write_text_atomic((out / "resolved.yaml").string(), resolved_yaml(p));
  log(fmt::format("done in {:.1f} s ({} DEM runs)", wall, dem_runs));
  write_text_atomic((out / "log.txt").string(), log_text);
}

}  // namespace creepdem
