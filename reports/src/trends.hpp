// Checking a trend the paper states against our sweep: the metric per sweep value, the change from the
// first to the last value, and the verdict.
#pragma once
#include <string>
#include <vector>

#include "report_spec.hpp"
#include "run_data.hpp"

namespace creepdem::report {

enum class Verdict { agrees, disagrees, untested };
const char* verdict_name(Verdict v);  // "AGREES", "DISAGREES", "NOT TESTED"
const char* verdict_class(Verdict v);  // CSS class

// The members sharing one value of the `over` axis (seeds, other axes: averaged).
struct TrendPoint {
  std::string x_text;  // as written in the sweep, e.g. "0.4 MPa"
  double x = 0;        // its leading number (inf for "inf"), NaN when it has none
  std::vector<std::string> members;
  std::vector<double> values;
  double mean = 0, min = 0, max = 0;
};

struct TrendResult {
  Verdict verdict = Verdict::untested;
  std::string over;                 // the axis used ("member": each member on its own)
  std::vector<TrendPoint> points;   // in the order of the axis
  double rel_change = 0;            // (last - first) / mean |value|   (increasing, decreasing)
  double worst_step = 0;            // the largest step against the expected direction, relative
  double spread = 0;                // (max - min) / mean |value|       (differs)
  std::string measured;             // our trend in words, with its numbers
  std::string reason;               // why this verdict, computed from the numbers
};

TrendResult evaluate_trend(const TrendSpec& spec, const Study& study);

// The metric of one member: a summary.results key or curve.<column>.<end|hold_end|max|mean>.
// NaN, with `problem` set, when it cannot be computed.
double member_metric(const TrendSpec& spec, const Member& m, std::string& problem);

// The leading number of a sweep value ("0.4 MPa" -> 0.4, "inf" -> inf); NaN when there is none.
double leading_number(const std::string& text);

// The shortest text that shows `v` to 4 significant digits ("n/a" for NaN).
std::string num(double v);

}  // namespace creepdem::report
