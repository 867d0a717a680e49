// Trend verdicts. A trend AGREES when the metric moves in the stated direction by at least the tolerance
// (relative to its mean magnitude) from the first to the last sweep value, with no step against the
// direction larger than the tolerance; a flat result is DISAGREES. For `differs`, the spread (max - min) over
// the values, relative to the mean magnitude, must exceed the tolerance. Numbers only: nothing is tuned.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "columns.hpp"
#include "trends.hpp"

namespace creepdem::report {

const char* verdict_name(Verdict v) {
  switch (v) {
    case Verdict::agrees: return "AGREES";
    case Verdict::disagrees: return "DISAGREES";
    case Verdict::untested: return "NOT TESTED";
  }
  return "?";
}

const char* verdict_class(Verdict v) {
  switch (v) {
    case Verdict::agrees: return "agrees";
    case Verdict::disagrees: return "disagrees";
    case Verdict::untested: return "untested";
  }
  return "";
}

std::string num(double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "∞" : "-∞";
  return fmt::format("{:.4g}", v);
}

double leading_number(const std::string& text) {
  std::string t = text;
  t.erase(0, t.find_first_not_of(" \t"));
  std::string lower = t;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  for (const char* inf : {".inf", "infinity", "inf"})
    if (lower.rfind(inf, 0) == 0) return HUGE_VAL;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  return end == t.c_str() ? NAN : v;
}

namespace {

const Curve* pick_curve(const TrendSpec& spec, const Member& m) {
  for (const auto& c : m.curves)
    if (glob_match(spec.curve, c.name)) return &c;
  return nullptr;
}

std::string pct(double rel) { return fmt::format("{:+.2f} %", 100 * rel); }

// Whole-curve comparison (metric curve.<column>, expect differs): every member's curve on the first one's
// times (linear interpolation inside the common time range); the largest gap between the highest and the
// lowest curve at one time, relative to the mean magnitude of all curves.
void compare_whole_curves(const TrendSpec& spec, const Study& st, TrendResult& r) {
  const std::string column = spec.metric.substr(6);
  struct Series {
    std::string member;
    std::vector<double> t, y;
  };
  std::vector<Series> all;
  for (const auto& m : st.members) {
    const Curve* c = pick_curve(spec, m);
    if (!c) {
      r.reason = fmt::format("member {} has no curve matching '{}'", m.label, spec.curve);
      return;
    }
    Series s{m.label, {}, {}};
    const auto t = c->at("time_s");
    std::vector<double> y;
    try {
      y = column_values(*c, column);
    } catch (const std::exception& e) {
      r.reason = e.what();
      return;
    }
    for (size_t k = 0; k < t.size(); ++k)
      if (std::isfinite(y[k])) s.t.push_back(t[k]), s.y.push_back(y[k]);
    if (s.t.size() < 2) {
      r.reason = fmt::format("member {}: fewer than 2 values of {}", m.label, column);
      return;
    }
    all.push_back(std::move(s));
  }
  if (all.size() < 2) {
    r.reason = "needs at least two runs (a sweep) to compare curves";
    return;
  }
  double t_lo = -HUGE_VAL, t_hi = HUGE_VAL;
  for (const auto& s : all) t_lo = std::max(t_lo, s.t.front()), t_hi = std::min(t_hi, s.t.back());
  double gap_max = 0, gap_t = 0, sum_abs = 0;
  size_t n_abs = 0;
  for (double t : all[0].t) {
    if (t < t_lo || t > t_hi) continue;
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const auto& s : all) {
      const auto it = std::lower_bound(s.t.begin(), s.t.end(), t);
      const size_t j = std::min<size_t>(size_t(it - s.t.begin()), s.t.size() - 1);
      double y = s.y[j];
      if (j > 0 && s.t[j] != t) {
        const double a = (t - s.t[j - 1]) / (s.t[j] - s.t[j - 1]);
        y = s.y[j - 1] + a * (s.y[j] - s.y[j - 1]);
      }
      lo = std::min(lo, y), hi = std::max(hi, y);
      sum_abs += std::fabs(y), ++n_abs;
    }
    if (hi - lo > gap_max) gap_max = hi - lo, gap_t = t;
  }
  const double mean_abs = n_abs ? sum_abs / double(n_abs) : 0;
  r.spread = mean_abs > 0 ? gap_max / mean_abs : 0;
  for (const auto& s : all) {
    TrendPoint p;
    p.x_text = s.member;
    p.x = NAN;
    p.members = {s.member};
    p.values = {s.y.back()};
    p.mean = p.min = p.max = s.y.back();
    r.points.push_back(p);
  }
  r.measured = fmt::format("the largest gap between the {} curves of {} is {} at t = {} s, {} of their mean magnitude {}",
                           all.size(), column, num(gap_max), num(gap_t), fmt::format("{:.2f} %", 100 * r.spread), num(mean_abs));
  const bool differ = r.spread > spec.tolerance;
  r.verdict = differ ? Verdict::agrees : Verdict::disagrees;
  r.reason = differ ? fmt::format("the curves differ by more than the tolerance ({:.2f} % > {:.2f} %)", 100 * r.spread, 100 * spec.tolerance)
                    : fmt::format("the curves coincide within the tolerance ({:.2f} % <= {:.2f} %)", 100 * r.spread, 100 * spec.tolerance);
}

}  // namespace

double member_metric(const TrendSpec& spec, const Member& m, std::string& problem) {
  const std::string who = m.label.empty() ? "the run" : "member " + m.label;
  if (spec.metric.rfind("curve.", 0) != 0) {
    if (!m.has_result(spec.metric)) {
      problem = fmt::format("{} has no result '{}' in summary.json", who, spec.metric);
      return NAN;
    }
    const double v = m.result(spec.metric);
    if (!std::isfinite(v)) problem = fmt::format("{}: result '{}' is not a finite number", who, spec.metric);
    return v;
  }
  const std::string rest = spec.metric.substr(6);
  const auto dot = rest.rfind('.');
  const std::string column = rest.substr(0, dot), stat = rest.substr(dot + 1);
  const Curve* c = pick_curve(spec, m);
  if (!c) {
    problem = fmt::format("{} has no curve matching '{}'", who, spec.curve);
    return NAN;
  }
  std::vector<double> y;
  try {
    y = column_values(*c, column);
  } catch (const std::exception& e) {
    problem = e.what();
    return NAN;
  }
  const auto& sig = c->at("stress_mpa");
  double acc = 0, best = -HUGE_VAL, last = NAN, last_loaded = NAN;
  size_t n = 0;
  for (size_t k = 0; k < y.size(); ++k) {
    if (!std::isfinite(y[k])) continue;
    acc += y[k], ++n, best = std::max(best, y[k]), last = y[k];
    if (sig[k] > 0) last_loaded = y[k];
  }
  if (n == 0) {
    problem = fmt::format("{}: curve '{}' has no value of {}", who, c->name, column);
    return NAN;
  }
  if (stat == "end") return last;
  if (stat == "max") return best;
  if (stat == "mean") return acc / double(n);
  if (std::isnan(last_loaded)) problem = fmt::format("{}: curve '{}' has no row under load", who, c->name);
  return last_loaded;  // hold_end
}

TrendResult evaluate_trend(const TrendSpec& spec, const Study& st) {
  TrendResult r;
  if (spec.metric.rfind("curve.", 0) == 0 && spec.metric.find('.', 6) == std::string::npos) {
    r.over = "member";
    compare_whole_curves(spec, st, r);
    return r;
  }
  if (!st.sweep || st.members.size() < 2) {
    r.reason = "a trend needs a sweep (this study is a single run)";
    return r;
  }
  // The axis: as given, the only sweep axis, or (for differs) each member on its own.
  r.over = spec.over;
  if (r.over.empty()) {
    if (st.sweep_axes.size() == 1) r.over = st.sweep_axes[0].first;
    else if (spec.expect == Expect::differs) r.over = "member";
    else {
      r.reason = fmt::format("the sweep has {} axes: say which one the trend is over ('over:')", st.sweep_axes.size());
      return r;
    }
  }
  for (const auto& m : st.members) {
    std::string x_text;
    if (r.over == "member") {
      x_text = m.label;
    } else {
      const auto it = std::find_if(m.overrides.begin(), m.overrides.end(), [&](const auto& kv) { return kv.first == r.over; });
      if (it == m.overrides.end()) {
        r.reason = fmt::format("member {} has no sweep value for '{}'", m.label, r.over);
        return r;
      }
      x_text = it->second;
    }
    std::string problem;
    const double v = member_metric(spec, m, problem);
    if (!problem.empty()) {
      r.reason = problem;
      return r;
    }
    auto p = std::find_if(r.points.begin(), r.points.end(), [&](const TrendPoint& q) { return q.x_text == x_text; });
    if (p == r.points.end()) {
      r.points.push_back(TrendPoint{x_text, r.over == "member" ? NAN : leading_number(x_text), {}, {}, 0, 0, 0});
      p = r.points.end() - 1;
    }
    p->members.push_back(m.label);
    p->values.push_back(v);
  }
  for (auto& p : r.points) {
    double s = 0;
    p.min = HUGE_VAL, p.max = -HUGE_VAL;
    for (double v : p.values) s += v, p.min = std::min(p.min, v), p.max = std::max(p.max, v);
    p.mean = s / double(p.values.size());
  }
  const bool numeric = std::all_of(r.points.begin(), r.points.end(), [](const TrendPoint& p) { return !std::isnan(p.x); });
  if (numeric)
    std::stable_sort(r.points.begin(), r.points.end(), [](const TrendPoint& a, const TrendPoint& b) { return a.x < b.x; });
  if (r.points.size() < 2) {
    r.reason = fmt::format("'{}' takes only one value in this sweep", r.over);
    return r;
  }
  double mean_abs = 0, lo = HUGE_VAL, hi = -HUGE_VAL;
  for (const auto& p : r.points) mean_abs += std::fabs(p.mean), lo = std::min(lo, p.mean), hi = std::max(hi, p.mean);
  mean_abs /= double(r.points.size());
  const double scale = mean_abs > 0 ? mean_abs : 1;
  r.spread = (hi - lo) / scale;

  std::string values;
  for (const auto& p : r.points)
    values += fmt::format("{}{} at {}{}", values.empty() ? "" : ", ", num(p.mean), p.x_text,
                          p.values.size() > 1 ? fmt::format(" (mean of {}, {}–{})", p.values.size(), num(p.min), num(p.max)) : "");
  const double tol = spec.tolerance;
  if (spec.expect == Expect::differs) {
    r.measured = fmt::format("{} = {}; spread (max − min) / mean = {:.2f} %", spec.metric, values, 100 * r.spread);
    const bool differ = r.spread > tol;
    r.verdict = differ ? Verdict::agrees : Verdict::disagrees;
    r.reason = differ ? fmt::format("the values differ by more than the tolerance ({:.2f} % > {:.2f} %)", 100 * r.spread, 100 * tol)
                      : fmt::format("the values coincide within the tolerance ({:.2f} % <= {:.2f} %)", 100 * r.spread, 100 * tol);
    return r;
  }
  const double dir = spec.expect == Expect::increasing ? 1.0 : -1.0;
  r.rel_change = (r.points.back().mean - r.points.front().mean) / scale;
  r.worst_step = 0;
  size_t worst_k = 0;
  for (size_t k = 0; k + 1 < r.points.size(); ++k) {
    const double step = dir * (r.points[k + 1].mean - r.points[k].mean) / scale;
    if (step < r.worst_step) r.worst_step = step, worst_k = k;
  }
  r.measured = fmt::format("{} = {}; change from {} to {}: {} of the mean magnitude {}", spec.metric, values,
                           r.points.front().x_text, r.points.back().x_text, pct(r.rel_change), num(mean_abs));
  if (!numeric) r.measured += fmt::format(" (the values of '{}' are not numbers: taken in sweep order)", r.over);
  const std::string want = spec.expect == Expect::increasing ? "rise" : "fall";
  if (std::fabs(r.rel_change) < tol || r.rel_change == 0) {
    r.verdict = Verdict::disagrees;
    r.reason = fmt::format("flat: the change {} is within the tolerance ±{:.2f} %, the paper says it should {}",
                           pct(r.rel_change), 100 * tol, want);
  } else if (dir * r.rel_change < 0) {
    r.verdict = Verdict::disagrees;
    r.reason = fmt::format("opposite: it {} by {:.2f} %, the paper says it should {}", dir > 0 ? "falls" : "rises",
                           100 * std::fabs(r.rel_change), want);
  } else if (r.worst_step < -tol) {
    r.verdict = Verdict::disagrees;
    r.reason = fmt::format("not monotonic: from {} to {} it moves against the trend by {:.2f} % (tolerance {:.2f} %)",
                           r.points[worst_k].x_text, r.points[worst_k + 1].x_text, 100 * -r.worst_step, 100 * tol);
  } else {
    r.verdict = Verdict::agrees;
    r.reason = fmt::format("it {}s by {:.2f} % (more than the tolerance {:.2f} %), with no step against the trend beyond it",
                           want, 100 * std::fabs(r.rel_change), 100 * tol);
  }
  return r;
}

}  // namespace creepdem::report
