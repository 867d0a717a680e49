// Audit of the paper's Table 3 ("Micro material parameters for PFC") against Eq. 1 / Eq. 2 applied to
// Table 2: the pure logic (no engine types), used by the micro_parameters stage.
//
// Table 3 prints k in "MPa/m" and c in "MPa"; neither is a unit of a spring (N/m) or a dashpot (N*s/m), so
// each printed number is compared with our SI value divided by an APPARENT UNIT:
//   springs:  1e6 N/m  (= MN/m = kN/mm = "MPa*m"; i.e. N/mm / 1000), the unit that makes 2 E1 L read 2.21;
//   dashpots: 1e8 N*s/m (= 1e5 N*s/mm), inferred: no named unit fits; it is the power of ten that makes
//             2 eta2 L read 9.14 against the printed 9.2. Only the mantissa of a dashpot entry is tested.
// Besides this primary reading, every entry is evaluated under alternative readings (Table 2 column
// 25/40/60 C, nu = 0.25/0.35/0.5 for the (1+nu) factors, Eq. 2 as printed / rigid-aggregate limit / Eq. 1,
// and other unit scales) and the best one is reported, so a reader can see which reading reproduces what.
// Also reported per entry: the value the paper's OWN other entries imply (e.g. k_ms = printed k_mn x our
// k_ms/k_mn), and any other printed entry it equals; together they explain most mismatches.
#pragma once

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "eq12.hpp"

namespace creepdem::table3 {

using eq12::Macro;

enum class Contact { mortar_mortar, aggregate_mortar };
inline const char* contact_key(Contact c) { return c == Contact::mortar_mortar ? "mortar_mortar" : "aggregate_mortar"; }

// One printed entry of Table 3.
struct PaperEntry {
  std::string contact_type;  // as printed, e.g. "Mortar-mortar"
  Contact contact;
  std::string printed_name;  // as printed, e.g. "k_ksti"
  int entry;                 // eq12::Entry
  std::string printed;       // the printed number, verbatim ("2.20")
  double value;
  std::string printed_unit;  // "MPa/m" or "MPa"
};

struct Options {
  double temperature_c = 40, nu_mortar = 0.5, nu_eq2 = 0.25, nu_aggregate = 0.25;
  double E_aggregate = 55e9, L = 1e-3;        // Pa, m
  double spring_unit = 1e6, dashpot_unit = 1e8;  // N/m and N*s/m per printed unit (the apparent units)
  double tolerance = 0.01;                    // |relative difference| that counts as reproduced
};

struct Reading {
  double temperature_c = 0, nu = 0;
  std::string formula;
  double unit_si = 0, value = 0, rel_diff = HUGE_VAL;  // value in that unit; rel_diff = (paper - value)/value
  bool spring = true;
  std::string label() const;
  // Symmetric distance used to pick the best reading: |ln(paper / value)| (a factor 4 too high or too low
  // counts the same).
  double distance() const { return std::abs(std::log1p(rel_diff)); }
};

struct AuditRow {
  PaperEntry paper;
  std::string equation;                 // "Eq. 1 (nu = 0.5)" ...
  double ours_si = 0, ours_apparent = 0, rel_diff = 0;
  bool reproduced = false;
  Reading best;                         // best of all readings tried
  double implied = NAN, implied_rel_diff = NAN;  // what the paper's other entries imply
  std::string implied_by, equals, note;
};

struct Audit {
  std::vector<AuditRow> rows;
  std::vector<std::pair<const PaperEntry*, Reading>> readings;
  double ratio_paper = NAN, ratio_table2 = NAN;  // c_mn / c_kn printed (mortar row) vs eta1 / eta2
};

// Parses Table 3's printed parameter name ("k_mni", "k_ksti", or plain "k_mn"); -1 if unknown.
inline int entry_of(const std::string& printed) {
  static const std::map<std::string, int> m = {
      {"k_mni", eq12::k_mn}, {"k_msi", eq12::k_ms}, {"k_ksti", eq12::k_ks}, {"k_kni", eq12::k_kn},
      {"c_msi", eq12::c_ms}, {"c_mni", eq12::c_mn}, {"c_kni", eq12::c_kn}, {"c_ksti", eq12::c_ks}};
  if (auto it = m.find(printed); it != m.end()) return it->second;
  for (int e = 0; e < eq12::kEntryCount; ++e)
    if (printed == eq12::entry_name(e)) return e;
  return -1;
}

inline std::string fmt(double v, int digits = 4) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

inline std::string Reading::label() const {
  std::string s = "T=" + fmt(temperature_c) + "C";
  if (nu > 0) s += " nu=" + fmt(nu);
  return s + " " + formula + " in " + fmt(unit_si) + (spring ? " N/m" : " N*s/m");
}

inline eq12::Micro compute(Contact c, const std::string& formula, const Macro& m, double nu, const Options& o) {
  if (c == Contact::mortar_mortar || formula == "eq1") return eq12::eq1(m, nu, o.L);
  if (formula == "eq2_rigid") return eq12::eq2_rigid(m, nu, o.L);
  return eq12::eq2(m, o.E_aggregate, o.nu_aggregate, nu, o.L);
}

// Why an entry is not reproduced, beyond the computed facts; shown only for entries that fail the primary
// reading. Derived by hand from the facts the audit computes (see the stage's README section in datasets/).
inline std::string interpretation(Contact c, int e) {
  using namespace eq12;
  if (c == Contact::aggregate_mortar && e == k_mn)
    return "Eq. 2's series aggregate spring lowers k_mn by E/(E+E1); the printed value is Eq. 1's 2 E1 L";
  if (c == Contact::aggregate_mortar && e == k_ms)
    return "the printed value fits Eq. 2 with a rigid aggregate (2 E1 L/(1+nu)) = the row's own k_mn/(1+nu)";
  if (e == c_mn)
    return "a unit scale cannot change a ratio: with c_kn reproduced no reading of the units gives this c_mn; "
           "the eta1 it implies is in no column of Table 2";
  if (e == c_ms) return "follows from the printed c_mn by the (1+nu) factor; wrong because c_mn is";
  if (c == Contact::mortar_mortar && e == c_ks)
    return "the printed value equals this row's c_ms: probably copied from the neighbouring column";
  if (c == Contact::aggregate_mortar && e == c_kn)
    return "Eq. 2's c_kn is Eq. 1's; the mortar row's c_kn and this row's own c_ks both imply the value in "
           "paper_implied: probably a misprint";
  return "";
}

inline Audit run_audit(const std::map<double, Macro>& table2, const std::vector<PaperEntry>& paper, const Options& o) {
  Audit a;
  auto primary_macro = table2.find(o.temperature_c);
  if (primary_macro == table2.end())
    throw std::runtime_error("Table 2 has no column for " + fmt(o.temperature_c) + " C");
  const Macro& M = primary_macro->second;

  auto find_paper = [&](Contact c, int e) -> const PaperEntry* {
    for (const auto& p : paper)
      if (p.contact == c && p.entry == e) return &p;
    return nullptr;
  };
  auto primary = [&](Contact c) {
    return c == Contact::mortar_mortar ? eq12::eq1(M, o.nu_mortar, o.L)
                                       : eq12::eq2(M, o.E_aggregate, o.nu_aggregate, o.nu_eq2, o.L);
  };

  for (const auto& p : paper) {
    AuditRow r;
    r.paper = p;
    const bool spring = eq12::is_spring(p.entry);
    const double unit = spring ? o.spring_unit : o.dashpot_unit;
    const eq12::Micro ours = primary(p.contact);
    r.equation = p.contact == Contact::mortar_mortar ? "Eq. 1 (nu=" + fmt(o.nu_mortar) + ")"
                                                     : "Eq. 2 (nu=" + fmt(o.nu_eq2) + "; E=" + fmt(o.E_aggregate / 1e9) +
                                                           " GPa; G from nu_agg=" + fmt(o.nu_aggregate) + ")";
    r.ours_si = ours[size_t(p.entry)];
    r.ours_apparent = r.ours_si / unit;
    r.rel_diff = (p.value - r.ours_apparent) / r.ours_apparent;
    r.reproduced = std::abs(r.rel_diff) <= o.tolerance;

    // Alternative readings.
    std::vector<std::string> formulas = {p.contact == Contact::mortar_mortar ? "eq1" : "eq2"};
    if (p.contact == Contact::aggregate_mortar && p.entry == eq12::k_mn) formulas.push_back("eq1");
    if (p.contact == Contact::aggregate_mortar && p.entry == eq12::k_ms) formulas = {"eq2", "eq2_rigid", "eq1"};
    const std::vector<double> nus = eq12::is_shear(p.entry) ? std::vector<double>{0.25, 0.35, 0.5} : std::vector<double>{0};
    const std::vector<double> units = spring ? std::vector<double>{1e3, 1e6} : std::vector<double>{1e3, 1e6, 1e8, 1e9};
    for (const auto& [T, macro] : table2)
      for (const auto& f : formulas)
        for (double nu : nus)
          for (double u : units) {
            Reading rd;
            rd.temperature_c = T, rd.nu = nu, rd.formula = f, rd.unit_si = u, rd.spring = spring;
            rd.value = compute(p.contact, f, macro, nu > 0 ? nu : 0.25, o)[size_t(p.entry)] / u;
            rd.rel_diff = (p.value - rd.value) / rd.value;
            a.readings.emplace_back(&p, rd);
            if (!(rd.distance() >= r.best.distance())) r.best = rd;
          }

    // What the paper's own other entries imply, through the ratios of our equations.
    const PaperEntry* base = nullptr;
    double ratio = NAN;
    if (eq12::is_shear(p.entry)) {
      base = find_paper(p.contact, eq12::normal_partner(p.entry));
      ratio = ours[size_t(p.entry)] / ours[size_t(eq12::normal_partner(p.entry))];
    } else if (p.contact == Contact::aggregate_mortar) {
      base = find_paper(Contact::mortar_mortar, p.entry);
      ratio = ours[size_t(p.entry)] / primary(Contact::mortar_mortar)[size_t(p.entry)];
    }
    if (base) {
      r.implied = base->value * ratio;
      r.implied_rel_diff = (p.value - r.implied) / r.implied;
      r.implied_by = base->contact_type + " " + eq12::entry_name(base->entry) + " (" + base->printed + ") x " + fmt(ratio);
    }
    for (const auto& q : paper)
      if (&q != &p && std::abs(q.value - p.value) <= 0.005 * std::abs(p.value))
        r.equals += (r.equals.empty() ? "" : "; ") + q.contact_type + " " + eq12::entry_name(q.entry) + " (" + q.printed + ")";

    // The note: the computed facts first, then (for failures) the interpretation.
    auto pct = [](double d) { return fmt(100 * d, 3) + "%"; };
    std::string n = (r.reproduced ? "reproduced: " : "NOT reproduced: ") + r.equation + " gives " + fmt(r.ours_apparent) +
                    " (" + pct(r.rel_diff) + ")";
    const bool best_is_other = r.best.distance() < std::abs(std::log1p(r.rel_diff)) - 1e-12;
    if (!r.reproduced && best_is_other)
      n += "; best reading " + r.best.label() + " gives " + fmt(r.best.value) + " (" + pct(r.best.rel_diff) +
           (std::abs(r.best.rel_diff) <= o.tolerance ? " reproduces" : " does not reproduce") + ")";
    if (!r.reproduced && !std::isnan(r.implied))
      n += "; the paper's " + r.implied_by + " implies " + fmt(r.implied) + " (" + pct(r.implied_rel_diff) + ")";
    if (!r.reproduced && !eq12::is_shear(p.entry))
      if (const PaperEntry* s = find_paper(p.contact, p.entry + 4)) {  // the row's own shear partner
        const double back = s->value * ours[size_t(p.entry)] / ours[size_t(p.entry + 4)];
        n += "; this row's " + std::string(eq12::entry_name(s->entry)) + " (" + s->printed + ") implies " + fmt(back) +
             " (" + pct((p.value - back) / back) + ")";
      }
    if (!r.reproduced && p.entry == eq12::c_mn)
      if (const PaperEntry* kn = find_paper(p.contact, eq12::c_kn)) {
        n += "; unit-free: printed c_mn/c_kn = " + fmt(p.value / kn->value, 3) + " vs Table 2 eta1/eta2 =";
        for (const auto& [T, macro] : table2) n += " " + fmt(macro.eta1 / macro.eta2, 3) + " (" + fmt(T) + " C)";
      }
    if (!r.reproduced && p.entry == eq12::c_mn)
      n += "; as 2 eta1 L it means eta1 = " + fmt(p.value * unit / (2 * o.L) / 1e6) + " MPa*s (Table 2: " +
           fmt(M.eta1 / 1e6) + ")";
    if (!r.reproduced && !r.equals.empty()) n += "; equals printed " + r.equals;
    if (!r.reproduced) {
      const auto why = interpretation(p.contact, p.entry);
      if (!why.empty()) n += "; " + why;
    }
    std::replace(n.begin(), n.end(), ',', ';');  // keep the CSV cell free of commas
    r.note = n;
    a.rows.push_back(r);
  }

  const PaperEntry* cmn = find_paper(Contact::mortar_mortar, eq12::c_mn);
  const PaperEntry* ckn = find_paper(Contact::mortar_mortar, eq12::c_kn);
  if (cmn && ckn) a.ratio_paper = cmn->value / ckn->value;
  a.ratio_table2 = M.eta1 / M.eta2;
  return a;
}

}  // namespace creepdem::table3
