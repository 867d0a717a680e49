#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "html.hpp"
#include "tables.hpp"
#include "trends.hpp"

namespace creepdem::report {
namespace fs = std::filesystem;

namespace {

bool looks_numeric(const std::string& s) {
  if (s.empty()) return false;
  char* end = nullptr;
  (void)std::strtod(s.c_str(), &end);
  return end && *end == '\0';
}

std::string cell(const std::string& text) {
  return looks_numeric(text) ? "<td class=\"num\">" + esc(text) + "</td>" : "<td>" + esc(text) + "</td>";
}

std::string value_text(const Json& v) {
  if (v.is_number()) return num(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  if (v.is_null()) return "n/a";
  return v.dump();
}

// RFC 4180 fields: commas inside double quotes, "" for a quote.
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') out.back() += '"', ++k;
      else if (c == '"') quoted = false;
      else out.back() += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.emplace_back();
    } else if (c != '\r') {
      out.back() += c;
    }
  }
  return out;
}

std::string member_name(const Member& m) { return m.label.empty() ? "this run" : m.label; }

std::string overrides_text(const Member& m) {
  std::string s;
  for (const auto& [k, v] : m.overrides) s += (s.empty() ? "" : ", ") + k + " = " + v;
  return s;
}

}  // namespace

std::string relative_difference(double ours, double paper) {
  if (!std::isfinite(ours) || !std::isfinite(paper)) return "n/a";
  if (paper == 0) return fmt::format("{} (absolute)", num(ours - paper));
  return fmt::format("{:+.1f} %", 100 * (ours - paper) / std::fabs(paper));
}

std::string compare_table(const ReportSpec& spec, const Study& st) {
  if (spec.compare.empty()) return "";
  const bool any_tol = std::any_of(spec.compare.begin(), spec.compare.end(), [](const CompareSpec& c) { return !std::isnan(c.tolerance); });
  std::string h = "<h2>Our numbers beside the paper's</h2>\n<table class=\"compare\">\n<tr><th>quantity</th>";
  if (st.sweep) h += "<th>member</th>";
  h += "<th>paper</th><th>ours</th><th>unit</th><th>(ours − paper) / |paper|</th>";
  if (any_tol) h += "<th>within tolerance?</th>";
  h += "<th>where in the paper</th></tr>\n";
  for (const auto& c : spec.compare) {
    for (const auto& m : st.members) {
      if (st.sweep && !glob_match(c.members, m.label)) continue;
      const double ours = m.result(c.key) * c.scale;
      h += "<tr><td>" + esc(c.label) + " <code>" + esc(c.key) + "</code></td>";
      if (st.sweep) h += "<td>" + esc(member_name(m)) + "</td>";
      h += "<td class=\"num\">" + num(c.paper) + "</td>";
      if (!m.has_result(c.key)) h += "<td>missing: the run wrote no result <code>" + esc(c.key) + "</code></td>";
      else h += "<td class=\"num\">" + num(ours) + "</td>";
      h += "<td>" + esc(c.unit) + "</td><td class=\"num\">" + relative_difference(ours, c.paper) + "</td>";
      if (any_tol) {
        if (std::isnan(c.tolerance) || !std::isfinite(ours) || c.paper == 0) h += "<td></td>";
        else h += std::fabs(ours - c.paper) <= c.tolerance * std::fabs(c.paper)
                      ? fmt::format("<td>yes (±{:.0f} %)</td>", 100 * c.tolerance)
                      : fmt::format("<td>no (±{:.0f} %)</td>", 100 * c.tolerance);
      }
      h += "<td>" + esc(c.where) + "</td></tr>\n";
    }
  }
  h += "</table>\n";
  bool scaled = std::any_of(spec.compare.begin(), spec.compare.end(), [](const CompareSpec& c) { return c.scale != 1; });
  if (scaled) h += "<p class=\"lead\">Where a row has a scale factor (unit conversion), our value is shown after it.</p>\n";
  return h;
}

std::string spec_table(const TableSpec& t, const Study& st) {
  std::string h = t.title.empty() ? "" : "<h3>" + esc(t.title) + "</h3>\n";
  if (!t.csv.empty()) {
    fs::path file;
    std::vector<fs::path> tried;
    auto consider = [&](const fs::path& p) {
      tried.push_back(p);
      if (file.empty() && fs::exists(p)) file = p;
    };
    if (!st.sweep || t.member == "*") consider(st.folder / t.csv);
    for (const auto& m : st.members)
      if (st.sweep && glob_match(t.member, m.label)) consider(m.folder / t.csv);
    if (file.empty())
      return h + "<p class=\"note\">The run wrote no <code>" + esc(t.csv) + "</code> (looked in the study folder" +
             (st.sweep ? " and its members' folders" : "") + ").</p>\n";
    std::ifstream in(file);
    std::string line;
    h += "<div class=\"scroll\"><table>\n";
    size_t rows = 0;
    for (bool header = true; std::getline(in, line); header = false) {
      if (line.empty()) continue;
      if (++rows > 1000) {
        h += "<tr><td>… (first 1000 rows shown)</td></tr>\n";
        break;
      }
      h += "<tr>";
      for (const auto& f : csv_fields(line)) h += header ? "<th>" + esc(f) + "</th>" : cell(f);
      h += "</tr>\n";
    }
    h += "</table></div>\n";
    std::string where = file.string();
    if (where.rfind(st.folder.string(), 0) == 0) where = where.substr(st.folder.string().size() + 1);
    h += "<p class=\"lead\">" + (t.caption.empty() ? "" : esc(t.caption) + " ") + "From <code>" + esc(where) + "</code>.</p>\n";
    return h;
  }
  h += "<div class=\"scroll\"><table>\n<tr>";
  if (st.sweep) h += "<th>member</th><th>sweep values</th>";
  for (const auto& c : t.columns) h += "<th>" + esc(c.label) + (c.unit.empty() ? "" : " (" + esc(c.unit) + ")") + "</th>";
  h += "</tr>\n";
  for (const auto& m : st.members) {
    if (st.sweep && !glob_match(t.member, m.label)) continue;
    h += "<tr>";
    if (st.sweep) h += "<td>" + esc(m.label) + "</td><td>" + esc(overrides_text(m)) + "</td>";
    for (const auto& c : t.columns) {
      if (!m.has_result(c.key)) h += "<td>missing</td>";
      else if (m.summary["results"][c.key].is_number()) h += "<td class=\"num\">" + num(m.result(c.key) * c.scale) + "</td>";
      else h += "<td>" + esc(value_text(m.summary["results"][c.key])) + "</td>";
    }
    h += "</tr>\n";
  }
  h += "</table></div>\n";
  if (!t.caption.empty()) h += "<p class=\"lead\">" + esc(t.caption) + "</p>\n";
  return h;
}

std::string all_results_table(const Study& st) {
  std::vector<std::string> keys;
  for (const auto& m : st.members)
    if (m.summary.contains("results") && m.summary["results"].is_object())
      for (const auto& [k, v] : m.summary["results"].items())
        if (std::find(keys.begin(), keys.end(), k) == keys.end()) keys.push_back(k);
  if (keys.empty()) return "<p>The run wrote no results.</p>\n";
  std::string h = "<details><summary>All results of summary.json (" + std::to_string(keys.size()) + " values)</summary>\n<div class=\"scroll\"><table>\n<tr><th>result</th>";
  for (const auto& m : st.members) h += "<th>" + esc(member_name(m)) + "</th>";
  h += "</tr>\n";
  for (const auto& k : keys) {
    h += "<tr><td><code>" + esc(k) + "</code></td>";
    for (const auto& m : st.members) {
      if (!m.has_result(k)) h += "<td></td>";
      else if (m.summary["results"][k].is_number()) h += "<td class=\"num\">" + num(m.result(k)) + "</td>";
      else h += "<td>" + esc(value_text(m.summary["results"][k])) + "</td>";
    }
    h += "</tr>\n";
  }
  return h + "</table></div>\n</details>\n";
}

}  // namespace creepdem::report
