// Stage `micro_parameters`: the paper's Table 3 recomputed from its Table 2 by Eq. 1 (mortar-mortar) and
// Eq. 2 (aggregate-mortar), side by side with the printed Table 3, every entry with its relative difference
// and a reproduced yes/no with an explanation (table3_audit.hpp says how the printed units are read).
//
// Inputs (paths as in burgers_fit: absolute, or relative to `base_dir` / the working directory):
//   table2  datasets/table2_burgers.csv  temperature_c,E1_mpa,E2_mpa,eta1_mpa_s,eta2_mpa_s,r2
//   table3  datasets/table3_micro.csv    contact_type,column,parameter,printed_value,printed_unit
// The paper states neither the temperature of Table 3 nor the mortar's Poisson's ratio: `temperature_c` (40)
// and `nu_mortar` (0.5) are this stage's primary reading, and the alternatives are listed in readings_file.
// Outputs: audit_file (table3_audit.csv) and readings_file (table3_readings.csv) in the run folder, results
//   micro_<contact>_<entry>_n_per_m | _n_s_per_m   our value (SI) for the primary reading
//   table3_<contact>_<entry>_rel_diff              (paper - ours) / ours in the apparent unit
//   table3_<contact>_<entry>_reproduced            1 / 0 (|rel_diff| <= tolerance)
//   table3_entries, table3_reproduced_count, table3_not_reproduced (text list),
//   table3_c_mn_over_c_kn_paper, table2_eta1_over_eta2 (a unit-free check of the dashpots)
// and blackboard arrays micro_mortar_mortar / micro_aggregate_mortar (8 SI values, order of eq12::Entry).
#include <creepdem/stage_helper.hpp>

#include <cctype>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "csv_io.hpp"
#include "eq12.hpp"
#include "table3_audit.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;
namespace data = creepdem::data;
namespace t3 = creepdem::table3;

std::map<double, creepdem::eq12::Macro> read_table2(const std::filesystem::path& path) {
  const auto t = data::read_csv(path);
  const size_t c[5] = {t.column("temperature_c"), t.column("E1_mpa"), t.column("E2_mpa"), t.column("eta1_mpa_s"),
                       t.column("eta2_mpa_s")};
  std::map<double, creepdem::eq12::Macro> out;
  for (const auto& r : t.rows)  // MPa and MPa*s -> Pa and Pa*s
    out[t.number(r, c[0])] = {t.number(r, c[1]) * 1e6, t.number(r, c[2]) * 1e6, t.number(r, c[3]) * 1e6,
                              t.number(r, c[4]) * 1e6};
  if (out.empty()) throw data::CsvError(t.file + ": no rows");
  return out;
}

std::vector<t3::PaperEntry> read_table3(const std::filesystem::path& path) {
  const auto t = data::read_csv(path);
  const size_t cc = t.column("contact_type"), cp = t.column("parameter"), cv = t.column("printed_value"),
               cu = t.column("printed_unit");
  std::vector<t3::PaperEntry> out;
  for (const auto& r : t.rows) {
    t3::PaperEntry e;
    e.contact_type = r.fields[cc];
    std::string lower;
    for (char ch : e.contact_type) lower += char(std::tolower(static_cast<unsigned char>(ch)));
    if (lower == "mortar-mortar") e.contact = t3::Contact::mortar_mortar;
    else if (lower == "aggregate-mortar") e.contact = t3::Contact::aggregate_mortar;
    else throw data::CsvError(t.where(r) + ": unknown contact_type '" + e.contact_type + "'");
    e.printed_name = r.fields[cp];
    e.entry = t3::entry_of(e.printed_name);
    if (e.entry < 0) throw data::CsvError(t.where(r) + ": unknown parameter '" + e.printed_name + "'");
    e.printed = r.fields[cv];
    e.value = t.number(r, cv);
    e.printed_unit = r.fields[cu];
    out.push_back(e);
  }
  return out;
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

struct MicroParameters {
  static constexpr const char* name = "micro_parameters";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "Table 3 recomputed from Table 2 by Eq. 1 and Eq. 2, audited entry by entry";
  static constexpr const char* reads = "";
  static constexpr const char* writes = "micro_parameters";
  static constexpr creepdem_param_spec params[] = {
      creepdem::text_param("table2", "datasets/table2_burgers.csv", "Table 2 as CSV (MPa, MPa*s)"),
      creepdem::text_param("table3", "datasets/table3_micro.csv", "Table 3 as printed, CSV"),
      creepdem::text_param("base_dir", "", "folder that relative paths are relative to (empty: working directory)"),
      creepdem::number_param("temperature_c", "C", 40.0, -50.0, 200.0, "Table 2 column the primary reading uses"),
      creepdem::number_param("nu_mortar", "1", 0.5, 0.0, 0.5, "Poisson's ratio in Eq. 1 (not printed in the paper)"),
      creepdem::number_param("nu_eq2", "1", 0.25, 0.0, 0.5, "Poisson's ratio in Eq. 2's (1+nu) factors"),
      creepdem::number_param("nu_aggregate", "1", 0.25, 0.0, 0.5, "aggregate Poisson's ratio, for G (paper: 0.25)"),
      creepdem::number_param("aggregate_modulus", "Pa", 55e9, 1e6, 1e13, "aggregate Young's modulus (paper: 55 GPa)"),
      creepdem::number_param("L", "m", 1e-3, 1e-9, 1.0, "particle thickness L of Eq. 1/2 (paper: 1 mm)"),
      creepdem::number_param("spring_unit", "N/m", 1e6, 1e-12, 1e15, "N/m per printed stiffness unit (apparent)"),
      creepdem::number_param("dashpot_unit", "N*s/m", 1e8, 1e-12, 1e18, "N*s/m per printed viscosity unit (apparent)"),
      creepdem::number_param("tolerance", "1", 0.01, 0.0, 1.0, "|relative difference| counted as reproduced"),
      creepdem::text_param("audit_file", "table3_audit.csv", "audit CSV in the run folder"),
      creepdem::text_param("readings_file", "table3_readings.csv", "all readings tried, CSV in the run folder (empty: none)"),
  };

  static void run(StageContext& ctx) {
    t3::Options o;
    o.temperature_c = ctx.number("temperature_c");
    o.nu_mortar = ctx.number("nu_mortar");
    o.nu_eq2 = ctx.number("nu_eq2");
    o.nu_aggregate = ctx.number("nu_aggregate");
    o.E_aggregate = ctx.number("aggregate_modulus");
    o.L = ctx.number("L");
    o.spring_unit = ctx.number("spring_unit");
    o.dashpot_unit = ctx.number("dashpot_unit");
    o.tolerance = ctx.number("tolerance");

    const std::string base = ctx.text("base_dir");
    std::map<double, creepdem::eq12::Macro> table2;
    std::vector<t3::PaperEntry> table3;
    t3::Audit audit;
    try {
      table2 = read_table2(data::resolve(ctx.text("table2"), base));
      table3 = read_table3(data::resolve(ctx.text("table3"), base));
      audit = t3::run_audit(table2, table3, o);
    } catch (const std::exception& e) {
      throw StageError(std::string("micro_parameters: ") + e.what());
    }

    const std::string k_unit = t3::fmt(o.spring_unit) + " N/m", c_unit = t3::fmt(o.dashpot_unit) + " N*s/m";
    std::ostringstream csv;
    csv << "contact_type,parameter,printed_name,equation,ours_si,si_unit,ours_apparent,apparent_unit,paper,printed_unit,"
           "rel_diff,reproduced,best_reading,best_value,best_rel_diff,paper_implied,paper_implied_rel_diff,note\n";
    int reproduced = 0;
    std::string missing;
    for (const auto& r : audit.rows) {
      const bool spring = creepdem::eq12::is_spring(r.paper.entry);
      const std::string entry = creepdem::eq12::entry_name(r.paper.entry);
      const std::string key = std::string(t3::contact_key(r.paper.contact)) + "_" + entry;
      std::string eqn = r.equation;
      std::replace(eqn.begin(), eqn.end(), ',', ';');
      csv << r.paper.contact_type << ',' << entry << ',' << r.paper.printed_name << ',' << eqn << ','
          << data::fmt_num(r.ours_si, 8) << ',' << (spring ? "N/m" : "N*s/m") << ',' << data::fmt_num(r.ours_apparent, 5)
          << ',' << (spring ? k_unit : c_unit) << ',' << r.paper.printed << ',' << r.paper.printed_unit << ','
          << data::fmt_num(r.rel_diff, 4) << ',' << yes_no(r.reproduced) << ',' << r.best.label() << ','
          << data::fmt_num(r.best.value, 5) << ',' << data::fmt_num(r.best.rel_diff, 4) << ','
          << (std::isnan(r.implied) ? "" : data::fmt_num(r.implied, 5)) << ','
          << (std::isnan(r.implied_rel_diff) ? "" : data::fmt_num(r.implied_rel_diff, 4)) << ',' << r.note << '\n';
      ctx.set_result("micro_" + key + (spring ? "_n_per_m" : "_n_s_per_m"), r.ours_si);
      ctx.set_result("table3_" + key + "_rel_diff", r.rel_diff);
      ctx.set_result("table3_" + key + "_reproduced", r.reproduced ? 1.0 : 0.0);
      if (r.reproduced) ++reproduced;
      else missing += (missing.empty() ? "" : ", ") + std::string(t3::contact_key(r.paper.contact)) + " " + entry;
      if (!r.reproduced) ctx.log("micro_parameters: " + r.paper.contact_type + " " + entry + ": " + r.note);
    }
    ctx.set_result("table3_entries", double(audit.rows.size()));
    ctx.set_result("table3_reproduced_count", double(reproduced));
    ctx.set_result_text("table3_not_reproduced", missing);
    if (!std::isnan(audit.ratio_paper)) ctx.set_result("table3_c_mn_over_c_kn_paper", audit.ratio_paper);
    ctx.set_result("table2_eta1_over_eta2", audit.ratio_table2);

    // Our micro parameters for the contact stages, SI.
    const auto& M = table2.at(o.temperature_c);
    const auto mm = creepdem::eq12::eq1(M, o.nu_mortar, o.L);
    const auto am = creepdem::eq12::eq2(M, o.E_aggregate, o.nu_aggregate, o.nu_eq2, o.L);
    ctx.set_array("micro_mortar_mortar", std::vector<double>(mm.begin(), mm.end()));
    ctx.set_array("micro_aggregate_mortar", std::vector<double>(am.begin(), am.end()));

    const auto dir = std::filesystem::path(ctx.api->output_dir(ctx.h));
    try {
      data::write_text_atomic(dir / ctx.text("audit_file"), csv.str());
      if (const auto rf = ctx.text("readings_file"); !rf.empty()) {
        std::ostringstream rd;
        rd << "contact_type,parameter,temperature_c,nu,formula,unit_si,value,paper,rel_diff,reproduced\n";
        for (const auto& [p, r] : audit.readings)
          rd << p->contact_type << ',' << creepdem::eq12::entry_name(p->entry) << ',' << data::fmt_num(r.temperature_c)
             << ',' << (r.nu > 0 ? data::fmt_num(r.nu) : "") << ',' << r.formula << ',' << data::fmt_num(r.unit_si) << ','
             << data::fmt_num(r.value, 5) << ',' << p->printed << ',' << data::fmt_num(r.rel_diff, 4) << ','
             << yes_no(std::abs(r.rel_diff) <= o.tolerance) << '\n';
        data::write_text_atomic(dir / rf, rd.str());
      }
    } catch (const data::CsvError& e) {
      throw StageError(e.what());
    }
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(MicroParameters)
