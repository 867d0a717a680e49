// Stage `burgers_fit`: fits the Burger's creep compliance to measured (or reconstructed) creep curves and
// compares the four parameters with the paper's Table 2 (Ye et al. 2020, section 1.1).
//
//   J(t) = strain / stress = 1/E1 + t/eta1 + (1 - exp(-E2 t/eta2))/E2      (J in 1/MPa, t in s)
//
// Input: a curve file (curve,time_s,stress_mpa,temperature_c,strain). Time is taken from the moment the load
// was applied; only rows with stress > 0 enter the fit (rows with 0 stress, e.g. recovery, are skipped).
// Paths: `curves` and `reference` are used as given when absolute; relative ones are taken relative to
// `base_dir` when set, else to the working directory (pipelines in pipelines/ are run from the repository
// root, so "datasets/..." works there).
// Result keys use a tag per curve: "<T>C" (e.g. fit_40C_E1_mpa) when every curve has its own temperature,
// else the curve name (fit_<name>_E1_mpa). Parameters are in MPa and MPa*s as in Table 2 (the unit is in the
// key); rel_diff = (fit - Table 2) / Table 2; rel_se = relative standard error of the fitted parameter.
// Outputs: summary results, `output_file` (CSV, in the run folder, written atomically), and curve rows
// data_<name> (the samples fitted) and fit_<name> (stress x fitted J at the same times).
#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "burgers_lm.hpp"
#include "csv_io.hpp"
#include "curve_file.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;
namespace data = creepdem::data;

struct Table2Row {
  double temperature_c, E1, E2, eta1, eta2, r2;
};

// The reference table (datasets/table2_burgers.csv): temperature_c,E1_mpa,E2_mpa,eta1_mpa_s,eta2_mpa_s,r2.
std::vector<Table2Row> read_reference(const std::filesystem::path& path) {
  const auto t = data::read_csv(path);
  const size_t c[6] = {t.column("temperature_c"), t.column("E1_mpa"), t.column("E2_mpa"),
                       t.column("eta1_mpa_s"), t.column("eta2_mpa_s"), t.column("r2")};
  std::vector<Table2Row> rows;
  for (const auto& r : t.rows)
    rows.push_back({t.number(r, c[0]), t.number(r, c[1]), t.number(r, c[2]), t.number(r, c[3]), t.number(r, c[4]),
                    t.number(r, c[5])});
  return rows;
}

std::vector<std::string> split_names(const std::string& s) {
  std::vector<std::string> out;
  for (auto& f : data::split_fields(s))
    if (!f.empty()) out.push_back(f);
  return out;
}

std::string temperature_tag(double T) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%gC", T);
  std::string s = buf;
  for (auto& ch : s)
    if (ch == '.' || ch == '-') ch = ch == '.' ? 'p' : 'm';  // 22.5 C -> 22p5C: keys stay identifiers
  return s;
}

struct BurgersFitStage {
  static constexpr const char* name = "burgers_fit";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "fits the Burger's creep compliance to curves in a file by Levenberg-Marquardt; compares with Table 2";
  static constexpr const char* reads = "";
  static constexpr const char* writes = "burgers_fit";
  static constexpr creepdem_param_spec params[] = {
      creepdem::text_param("curves", "datasets/bending_creep_reconstructed.csv",
                           "curve file (curve,time_s,stress_mpa,temperature_c,strain)"),
      creepdem::text_param("select", "", "comma-separated curve names to fit (empty: all)"),
      creepdem::text_param("reference", "datasets/table2_burgers.csv",
                           "Table 2 as CSV, matched by temperature (empty: no comparison)"),
      creepdem::text_param("base_dir", "", "folder that relative paths are relative to (empty: working directory)"),
      creepdem::text_param("output_file", "burgers_fit.csv", "CSV written into the run folder (empty: none)"),
  };

  static void run(StageContext& ctx) {
    const std::string base = ctx.text("base_dir");
    const auto curve_path = data::resolve(ctx.text("curves"), base);
    std::vector<data::CurveData> curves;
    std::vector<Table2Row> ref;
    try {
      curves = data::read_curve_file(curve_path);
      if (!ctx.text("reference").empty()) ref = read_reference(data::resolve(ctx.text("reference"), base));
    } catch (const data::CsvError& e) {
      throw StageError(e.what());
    }

    // Selection, in the file's order; every name asked for must exist.
    const auto wanted = split_names(ctx.text("select"));
    std::vector<const data::CurveData*> chosen;
    for (const auto& c : curves)
      if (wanted.empty() || std::find(wanted.begin(), wanted.end(), c.name) != wanted.end()) chosen.push_back(&c);
    for (const auto& w : wanted) {
      bool found = false;
      for (const auto& c : curves) found = found || c.name == w;
      if (!found) {
        std::string names;
        for (const auto& c : curves) names += (names.empty() ? "" : ", ") + c.name;
        throw StageError(curve_path.string() + ": no curve '" + w + "' (the file has: " + names + ")");
      }
    }

    // One temperature per curve; tags by temperature when they are all different.
    std::vector<double> temps;
    std::set<double> distinct;
    for (const auto* c : chosen) {
      for (size_t k = 0; k < c->temperature_c.size(); ++k)
        if (std::abs(c->temperature_c[k] - c->temperature_c[0]) > 1e-9)
          throw StageError(curve_path.string() + ":" + std::to_string(c->lines[k]) + ": temperature changes within curve '" +
                           c->name + "'");
      temps.push_back(c->temperature_c[0]);
      distinct.insert(c->temperature_c[0]);
    }
    const bool by_temperature = distinct.size() == chosen.size();

    std::ostringstream csv;
    csv << "curve,temperature_c,samples,stress_mpa,E1_mpa,E2_mpa,eta1_mpa_s,eta2_mpa_s,retardation_time_s,r2,"
           "E1_rel_se,E2_rel_se,eta1_rel_se,eta2_rel_se,"
           "paper_E1_mpa,paper_E2_mpa,paper_eta1_mpa_s,paper_eta2_mpa_s,paper_r2,"
           "E1_rel_diff,E2_rel_diff,eta1_rel_diff,eta2_rel_diff\n";
    double worst = 0;
    int compared = 0;
    for (size_t ci = 0; ci < chosen.size(); ++ci) {
      const auto& c = *chosen[ci];
      std::vector<double> t, J, sig;
      for (size_t k = 0; k < c.time_s.size(); ++k) {
        if (!(c.stress_mpa[k] > 0)) continue;
        if (c.time_s[k] < 0)
          throw StageError(curve_path.string() + ":" + std::to_string(c.lines[k]) +
                           ": loaded sample before t = 0 (time is counted from the moment the load is applied)");
        t.push_back(c.time_s[k]), J.push_back(c.strain[k] / c.stress_mpa[k]), sig.push_back(c.stress_mpa[k]);
      }
      if (t.size() < 8)
        throw StageError(curve_path.string() + ": curve '" + c.name + "' has " + std::to_string(t.size()) +
                         " loaded samples; the four-parameter fit needs at least 8");
      const auto f = creepdem::burgers_fit::fit(t, J);
      if (!f.converged)
        throw StageError("burgers_fit: no Burger's fit with positive parameters for curve '" + c.name + "'");

      const std::string tag = by_temperature ? temperature_tag(temps[ci]) : c.name;
      const std::string key = "fit_" + tag + "_";
      const double vals[4] = {f.E1(), f.E2(), f.eta1(), f.eta2()};
      const char* names[4] = {"E1_mpa", "E2_mpa", "eta1_mpa_s", "eta2_mpa_s"};
      for (int i = 0; i < 4; ++i) ctx.set_result(key + names[i], vals[i]);
      ctx.set_result(key + "retardation_time_s", f.tau);
      ctx.set_result(key + "r2", f.r2);
      ctx.set_result(key + "samples", double(t.size()));

      double sigma_mean = 0;
      for (double s : sig) sigma_mean += s;
      sigma_mean /= double(sig.size());
      csv << c.name << ',' << data::fmt_num(temps[ci]) << ',' << t.size() << ',' << data::fmt_num(sigma_mean);
      for (double v : vals) csv << ',' << data::fmt_num(v, 8);
      csv << ',' << data::fmt_num(f.tau, 8) << ',' << data::fmt_num(f.r2, 8);
      // rel_std_err is ordered E1, eta1, E2, eta2; the CSV lists E1, E2, eta1, eta2.
      for (int i : {0, 2, 1, 3}) csv << ',' << data::fmt_num(f.rel_std_err[size_t(i)], 4);

      std::optional<Table2Row> paper;
      for (const auto& r : ref)
        if (std::abs(r.temperature_c - temps[ci]) < 1e-6) paper = r;
      std::string log = "burgers_fit: " + c.name + ": E1 " + data::fmt_num(vals[0], 5) + " MPa, E2 " +
                        data::fmt_num(vals[1], 5) + " MPa, eta1 " + data::fmt_num(vals[2], 5) + " MPa*s, eta2 " +
                        data::fmt_num(vals[3], 5) + " MPa*s, R^2 " + data::fmt_num(f.r2, 6);
      if (paper) {
        const double p[4] = {paper->E1, paper->E2, paper->eta1, paper->eta2};
        for (double v : p) csv << ',' << data::fmt_num(v);
        csv << ',' << data::fmt_num(paper->r2);
        const char* diff_names[4] = {"E1_rel_diff", "E2_rel_diff", "eta1_rel_diff", "eta2_rel_diff"};
        for (int i = 0; i < 4; ++i) {
          const double d = (vals[i] - p[i]) / p[i];
          worst = std::max(worst, std::abs(d));
          ctx.set_result(key + diff_names[i], d);
          csv << ',' << data::fmt_num(d, 4);
        }
        ++compared;
        log += " (largest difference to Table 2 so far " + data::fmt_num(100 * worst, 3) + "%)";
      } else {
        csv << ",,,,,,,,,";
      }
      csv << '\n';
      ctx.log(log);

      // Curves for the report: the samples fitted and the fitted strain at the same times.
      for (size_t k = 0; k < t.size(); ++k) {
        ctx.check(ctx.api->add_curve_row(ctx.h, ("data_" + c.name).c_str(), t[k], sig[k], temps[ci], J[k] * sig[k]),
                  "add_curve_row");
        ctx.check(ctx.api->add_curve_row(ctx.h, ("fit_" + c.name).c_str(), t[k], sig[k], temps[ci], f.J(t[k]) * sig[k]),
                  "add_curve_row");
      }
      ctx.progress(double(ci + 1) / double(chosen.size()), "fitting " + c.name);
    }
    ctx.set_result("fit_curve_count", double(chosen.size()));
    if (compared > 0) ctx.set_result("fit_max_abs_rel_diff", worst);

    const std::string out = ctx.text("output_file");
    if (!out.empty()) {
      try {
        data::write_text_atomic(std::filesystem::path(ctx.api->output_dir(ctx.h)) / out, csv.str());
      } catch (const data::CsvError& e) {
        throw StageError(e.what());
      }
    }
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(BurgersFitStage)
