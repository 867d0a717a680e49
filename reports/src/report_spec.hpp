// The `report:` section of a pipeline (schema in reports/README.md), parsed and checked.
#pragma once
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace creepdem::report {

// A figure: one or more curves of curves.csv, y against x.
struct FigureSpec {
  std::string id, title, paper, caption;
  std::string x = "time_s", y = "strain", x_label, y_label;
  double x_scale = 1, y_scale = 1;
  bool log_x = false, log_y = false;
  std::vector<std::string> curves = {"*"};  // globs over curve names ("<member>/<curve>" in a sweep)
  std::vector<std::string> points;          // of those, the ones drawn as points (e.g. measured data), not lines
  std::string reference_csv, reference_label = "paper";  // optional overlay (curve format file)
  std::vector<std::string> reference_curves = {"*"};
};

// One of our summary values beside the paper's.
struct CompareSpec {
  std::string key, label, unit, where;
  double paper = NAN;
  double scale = 1;            // our value is multiplied by this before the comparison (unit conversion)
  std::string members = "*";   // in a sweep: which members (glob over member labels)
  double tolerance = NAN;      // optional relative tolerance: the row then says within / outside
};

enum class Expect { increasing, decreasing, differs };

// A trend the paper states, checked over the sweep members.
struct TrendSpec {
  std::string statement, over, metric, curve = "*", why_if_disagree, why_if_agree, paper;
  Expect expect = Expect::increasing;
  double tolerance = 0.01;     // relative: a change below it is flat; for `differs` the spread must exceed it
};

struct ColumnSpec {
  std::string key, label, unit;
  double scale = 1;
};

// A table: a CSV file the run wrote, or summary values (one row per sweep member).
struct TableSpec {
  std::string title, caption, csv, member = "*";
  std::vector<ColumnSpec> columns;
};

struct ReportSpec {
  bool given = false;  // the pipeline had a report section
  std::string title, text, paper;
  std::vector<FigureSpec> figures;
  std::vector<CompareSpec> compare;
  std::vector<TrendSpec> trends;
  std::vector<TableSpec> tables;
};

// Parses `node` (may be null: defaults); throws creepdem::Error naming `where` and the key.
ReportSpec parse_report_spec(const YAML::Node& node, const std::string& where);

// Shell-style glob with * and ? (no character classes).
bool glob_match(const std::string& pattern, const std::string& text);

const char* expect_name(Expect e);

}  // namespace creepdem::report
