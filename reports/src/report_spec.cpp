// Parsing and checking the `report:` section. Every error names the file, the entry and the key, and lists
// the keys that are allowed, so a typo in a pipeline is caught by `check_report_section` before a run.
#include <creepdem/errors.hpp>
#include <creepdem/report.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <set>

#include "report_spec.hpp"

namespace creepdem::report {

namespace {

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

std::string line_of(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? fmt::format(":{}", m.line + 1) : "";
}

// A context for messages: "file:line: report.figures[2]".
struct Where {
  std::string file, path;
  std::string at(const YAML::Node& n) const { return fmt::format("{}{}: {}", file, line_of(n), path); }
  Where sub(const std::string& p) const { return {file, path + p}; }
};

void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed, const Where& w) {
  if (!map.IsMap()) throw Error(fmt::format("{}: expected a mapping with keys: {}", w.at(map), joined(allowed)));
  for (const auto& kv : map) {
    const std::string k = kv.first.as<std::string>();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
      throw Error(fmt::format("{}: unknown key '{}'; expected one of: {}", w.at(kv.first), k, joined(allowed)));
  }
}

std::string text(const YAML::Node& map, const char* key, const Where& w, const std::string& def = "") {
  const YAML::Node n = map[key];
  if (!n) return def;
  if (!n.IsScalar()) throw Error(fmt::format("{}.{}: expected text", w.at(n), key));
  return n.Scalar();
}

double number(const YAML::Node& map, const char* key, const Where& w, double def) {
  const YAML::Node n = map[key];
  if (!n) return def;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not a scalar");
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(fmt::format("{}.{}: expected a number, got '{}'", w.at(n), key, n.IsScalar() ? n.Scalar() : "a list or mapping"));
  }
}

bool flag(const YAML::Node& map, const char* key, const Where& w) {
  const YAML::Node n = map[key];
  if (!n) return false;
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    throw Error(fmt::format("{}.{}: expected true or false", w.at(n), key));
  }
}

// A string or a list of strings.
std::vector<std::string> text_list(const YAML::Node& map, const char* key, const Where& w, std::vector<std::string> def) {
  const YAML::Node n = map[key];
  if (!n) return def;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) throw Error(fmt::format("{}.{}: expected text or a list of text", w.at(n), key));
  std::vector<std::string> out;
  for (const auto& x : n) {
    if (!x.IsScalar()) throw Error(fmt::format("{}.{}: expected text or a list of text", w.at(n), key));
    out.push_back(x.Scalar());
  }
  return out;
}

YAML::Node list(const YAML::Node& map, const char* key, const Where& w) {
  const YAML::Node n = map[key];
  if (n && !n.IsSequence()) throw Error(fmt::format("{}.{}: expected a list", w.at(n), key));
  return n;
}

const std::vector<std::string> kColumns = {"time_s", "time_min", "time_h", "stress_mpa", "temperature_c", "strain", "compliance"};

std::string column_name(const YAML::Node& map, const char* key, const Where& w, const std::string& def) {
  // Any column of curves.csv is accepted (extra columns too); only the empty name is wrong.
  const std::string c = text(map, key, w, def);
  if (c.empty()) throw Error(fmt::format("{}.{}: empty column name; e.g. one of {}", w.at(map), key, joined(kColumns)));
  return c;
}

FigureSpec parse_figure(const YAML::Node& n, const Where& w, std::set<std::string>& ids) {
  check_keys(n, {"id", "title", "paper", "caption", "x", "y", "x_label", "y_label", "x_scale", "y_scale", "log_x",
                 "log_y", "curves", "points", "reference"}, w);
  FigureSpec f;
  f.id = text(n, "id", w);
  if (f.id.empty()) throw Error(fmt::format("{}: a figure needs an 'id' (its file name, e.g. fig9)", w.at(n)));
  for (char c : f.id)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-'))
      throw Error(fmt::format("{}.id: '{}' may hold only letters, digits, '_' and '-'", w.at(n), f.id));
  if (!ids.insert(f.id).second) throw Error(fmt::format("{}.id: two figures are named '{}'", w.at(n), f.id));
  f.title = text(n, "title", w, f.id);
  f.paper = text(n, "paper", w);
  f.caption = text(n, "caption", w);
  f.x = column_name(n, "x", w, "time_s");
  f.y = column_name(n, "y", w, "strain");
  f.x_label = text(n, "x_label", w);
  f.y_label = text(n, "y_label", w);
  f.x_scale = number(n, "x_scale", w, 1);
  f.y_scale = number(n, "y_scale", w, 1);
  f.log_x = flag(n, "log_x", w);
  f.log_y = flag(n, "log_y", w);
  f.curves = text_list(n, "curves", w, {"*"});
  f.points = text_list(n, "points", w, {});
  if (const YAML::Node r = n["reference"]) {
    const Where wr = w.sub(".reference");
    check_keys(r, {"csv", "label", "curves"}, wr);
    f.reference_csv = text(r, "csv", wr);
    if (f.reference_csv.empty()) throw Error(fmt::format("{}: needs 'csv' (a curve file, relative to the pipeline file)", wr.at(r)));
    f.reference_label = text(r, "label", wr, "paper");
    f.reference_curves = text_list(r, "curves", wr, {"*"});
  }
  return f;
}

CompareSpec parse_compare(const YAML::Node& n, const Where& w) {
  check_keys(n, {"key", "label", "paper", "unit", "where", "scale", "members", "tolerance"}, w);
  CompareSpec c;
  c.key = text(n, "key", w);
  if (c.key.empty()) throw Error(fmt::format("{}: needs 'key' (a summary.results key)", w.at(n)));
  if (!n["paper"]) throw Error(fmt::format("{}: needs 'paper' (the paper's number)", w.at(n)));
  c.paper = number(n, "paper", w, NAN);
  c.label = text(n, "label", w, c.key);
  c.unit = text(n, "unit", w);
  c.where = text(n, "where", w);
  c.scale = number(n, "scale", w, 1);
  c.members = text(n, "members", w, "*");
  c.tolerance = number(n, "tolerance", w, NAN);
  return c;
}

TrendSpec parse_trend(const YAML::Node& n, const Where& w) {
  check_keys(n, {"statement", "over", "metric", "curve", "expect", "tolerance", "why_if_disagree", "why_if_agree", "paper"}, w);
  TrendSpec t;
  t.statement = text(n, "statement", w);
  t.metric = text(n, "metric", w);
  if (t.statement.empty() || t.metric.empty())
    throw Error(fmt::format("{}: needs 'statement' (the paper's claim) and 'metric' (a summary.results key or curve.<column>.<stat>)", w.at(n)));
  const std::string e = text(n, "expect", w);
  if (e == "increasing") t.expect = Expect::increasing;
  else if (e == "decreasing") t.expect = Expect::decreasing;
  else if (e == "differs") t.expect = Expect::differs;
  else throw Error(fmt::format("{}.expect: '{}' is not one of: increasing, decreasing, differs", w.at(n), e));
  t.over = text(n, "over", w);
  t.curve = text(n, "curve", w, "*");
  t.tolerance = number(n, "tolerance", w, 0.01);
  if (!(t.tolerance >= 0)) throw Error(fmt::format("{}.tolerance: must be >= 0", w.at(n)));
  t.why_if_disagree = text(n, "why_if_disagree", w);
  t.why_if_agree = text(n, "why_if_agree", w);
  t.paper = text(n, "paper", w);
  const auto dot = t.metric.find('.');
  if (t.metric.rfind("curve.", 0) == 0) {
    const std::string rest = t.metric.substr(6);
    const auto d2 = rest.find('.');
    const std::string stat = d2 == std::string::npos ? "" : rest.substr(d2 + 1);
    const bool whole = d2 == std::string::npos;
    if (whole && t.expect != Expect::differs)
      throw Error(fmt::format("{}.metric: '{}' compares whole curves and needs expect: differs; for a trend use curve.<column>.<end|hold_end|max|mean>",
                              w.at(n), t.metric));
    if (!whole && stat != "end" && stat != "hold_end" && stat != "max" && stat != "mean")
      throw Error(fmt::format("{}.metric: '{}': the statistic must be end, hold_end, max or mean", w.at(n), t.metric));
  } else if (dot != std::string::npos) {
    throw Error(fmt::format("{}.metric: '{}': a summary.results key has no '.'; curve metrics start with 'curve.'", w.at(n), t.metric));
  }
  return t;
}

TableSpec parse_table(const YAML::Node& n, const Where& w) {
  check_keys(n, {"title", "caption", "csv", "member", "columns"}, w);
  TableSpec t;
  t.title = text(n, "title", w);
  t.caption = text(n, "caption", w);
  t.csv = text(n, "csv", w);
  t.member = text(n, "member", w, "*");
  if (const YAML::Node cols = list(n, "columns", w)) {
    for (size_t k = 0; k < cols.size(); ++k) {
      const Where wc = w.sub(fmt::format(".columns[{}]", k));
      ColumnSpec c;
      if (cols[k].IsScalar()) {
        c.key = cols[k].Scalar();
      } else {
        check_keys(cols[k], {"key", "label", "unit", "scale"}, wc);
        c.key = text(cols[k], "key", wc);
        c.label = text(cols[k], "label", wc);
        c.unit = text(cols[k], "unit", wc);
        c.scale = number(cols[k], "scale", wc, 1);
      }
      if (c.key.empty()) throw Error(fmt::format("{}: a column needs a 'key'", wc.at(cols[k])));
      if (c.label.empty()) c.label = c.key;
      t.columns.push_back(c);
    }
  }
  if (t.csv.empty() == t.columns.empty())
    throw Error(fmt::format("{}: a table needs either 'csv' (a file the run wrote) or 'columns' (summary.results keys)", w.at(n)));
  return t;
}

}  // namespace

const char* expect_name(Expect e) {
  switch (e) {
    case Expect::increasing: return "increasing";
    case Expect::decreasing: return "decreasing";
    case Expect::differs: return "differs";
  }
  return "?";
}

bool glob_match(const std::string& p, const std::string& s) {
  // Iterative matcher with backtracking to the last '*'.
  size_t i = 0, j = 0, star = std::string::npos, mark = 0;
  while (j < s.size()) {
    if (i < p.size() && (p[i] == '?' || p[i] == s[j])) {
      ++i, ++j;
    } else if (i < p.size() && p[i] == '*') {
      star = i++, mark = j;
    } else if (star != std::string::npos) {
      i = star + 1, j = ++mark;
    } else {
      return false;
    }
  }
  while (i < p.size() && p[i] == '*') ++i;
  return i == p.size();
}

ReportSpec parse_report_spec(const YAML::Node& node, const std::string& file) {
  ReportSpec r;
  if (!node || node.IsNull()) return r;
  const Where w{file, "report"};
  check_keys(node, {"title", "text", "paper", "figures", "compare", "trends", "tables"}, w);
  r.given = true;
  r.title = text(node, "title", w);
  r.text = text(node, "text", w);
  r.paper = text(node, "paper", w);
  std::set<std::string> ids;
  if (const YAML::Node fs = list(node, "figures", w))
    for (size_t k = 0; k < fs.size(); ++k) r.figures.push_back(parse_figure(fs[k], w.sub(fmt::format(".figures[{}]", k)), ids));
  if (const YAML::Node cs = list(node, "compare", w))
    for (size_t k = 0; k < cs.size(); ++k) r.compare.push_back(parse_compare(cs[k], w.sub(fmt::format(".compare[{}]", k))));
  if (const YAML::Node ts = list(node, "trends", w))
    for (size_t k = 0; k < ts.size(); ++k) r.trends.push_back(parse_trend(ts[k], w.sub(fmt::format(".trends[{}]", k))));
  if (const YAML::Node ts = list(node, "tables", w))
    for (size_t k = 0; k < ts.size(); ++k) r.tables.push_back(parse_table(ts[k], w.sub(fmt::format(".tables[{}]", k))));
  return r;
}

}  // namespace creepdem::report

namespace creepdem {

void check_report_section(const YAML::Node& report, const std::string& where) {
  (void)report::parse_report_spec(report, where);
}

void check_report_sections(const std::filesystem::path& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw Error(fmt::format("{}: cannot be read", file.string()));
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}:{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  if (!root.IsMap()) return;  // load_pipeline reports that
  check_report_section(root["report"], file.string());
  if (const YAML::Node studies = root["studies"]; studies && studies.IsSequence())
    for (const auto& st : studies)
      if (st.IsScalar()) check_report_sections(file.parent_path() / st.Scalar());
}

}  // namespace creepdem
