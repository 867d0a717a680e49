// Residual statistics (see diagnose_stats.hpp): each is a direct look at one signature in the curves.
#include <creepdem/diagnose_fit.hpp>
#include <creepdem/diagnose_stats.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>

namespace creepdem::diagnose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void scaling_statistics(const FitData& d, Statistics& s) {
  double smm = 0, sss = 0, chi_base = 0;
  size_t n = 0;
  std::vector<double> a, se;
  for (const auto& c : d.curves) {
    double cm = 0, cs = 0;
    for (size_t i = 0; i < c.size(); ++i) {
      cm += c.weight[i] * c.measured[i] * c.simulated[i], cs += c.weight[i] * c.simulated[i] * c.simulated[i];
      chi_base += c.weight[i] * std::pow(c.measured[i] - c.simulated[i], 2);
    }
    smm += cm, sss += cs, n += c.size();
    if (cs > 0) a.push_back(cm / cs), se.push_back(1 / std::sqrt(cs));
  }
  s.base_rms_over_noise = std::sqrt(chi_base / double(n));
  s.scale_factor = sss > 0 ? smm / sss : kNaN;
  double chi = 0;
  for (const auto& c : d.curves)
    for (size_t i = 0; i < c.size(); ++i) chi += c.weight[i] * std::pow(c.measured[i] - s.scale_factor * c.simulated[i], 2);
  s.scaled_rms_over_noise = std::sqrt(chi / double(n));
  s.scale_factor_se = sss > 0 ? s.scaled_rms_over_noise / std::sqrt(sss) : kNaN;
  double q = 0;
  for (size_t k = 0; k < a.size(); ++k) q += std::pow((a[k] - s.scale_factor) / se[k], 2);
  s.curve_factor_chi2 = a.size() > 1 ? q / double(a.size() - 1) : kNaN;
}

// Compliance at the end of loading (mean of the last 5 loaded samples) against the loading stress, per group.
void nonlinearity_statistics(const FitData& d, Statistics& s) {
  std::map<int, std::vector<size_t>> by_group;
  for (size_t k = 0; k < d.curves.size(); ++k) by_group[d.curves[k].group].push_back(k);
  double num = 0, den = 0, num_s = 0;  // pooled within-group regression of ln J on ln sigma
  for (const auto& [g, ks] : by_group) {
    std::vector<double> x, ym, ys, w;
    for (size_t k : ks) {
      const FitCurve& c = d.curves[k];
      if (c.load_end < c.load_begin + 5) continue;
      double m = 0, sim = 0, var = 0;
      for (size_t i = c.load_end - 5; i < c.load_end; ++i) m += c.measured[i] / 5, sim += c.simulated[i] / 5, var += 1 / c.weight[i] / 25;
      if (m <= 0 || sim <= 0) continue;
      x.push_back(std::log(c.load_mpa)), ym.push_back(std::log(m / c.load_mpa)), ys.push_back(std::log(sim / c.load_mpa));
      w.push_back(m * m / var);  // 1 / var(ln J)
    }
    if (x.size() < 2) continue;
    double sw = 0, mx = 0, mym = 0, mys = 0;
    for (size_t i = 0; i < x.size(); ++i) sw += w[i], mx += w[i] * x[i], mym += w[i] * ym[i], mys += w[i] * ys[i];
    mx /= sw, mym /= sw, mys /= sw;
    for (size_t i = 0; i < x.size(); ++i) {
      num += w[i] * (x[i] - mx) * (ym[i] - mym), num_s += w[i] * (x[i] - mx) * (ys[i] - mys);
      den += w[i] * (x[i] - mx) * (x[i] - mx);
    }
  }
  s.several_stresses = den > 0;
  s.stress_exponent = den > 0 ? num / den : kNaN;
  s.stress_exponent_simulated = den > 0 ? num_s / den : kNaN;
  s.stress_exponent_se = den > 0 ? 1 / std::sqrt(den) : kNaN;
}

// Creep rate in 5 windows of each loading phase (weighted straight lines): the smallest rate of windows 2-4
// against the rate of the last one. A viscoelastic body under constant stress creeps ever more slowly
// (however nonlinear its dashpots), so a last window faster than an earlier one, beyond its errors, is an
// accelerating (tertiary) creep.
void tertiary_statistics(const FitData& d, Statistics& s) {
  constexpr int kWindows = 5;
  s.late_acceleration_z = -std::numeric_limits<double>::infinity();
  for (const auto& c : d.curves) {
    const size_t n = c.load_end - c.load_begin;
    if (n < 5 * kWindows) continue;
    double rate[kWindows], se[kWindows];
    for (int w = 0; w < kWindows; ++w) {
      const size_t a = c.load_begin + n * size_t(w) / kWindows, b = c.load_begin + n * size_t(w + 1) / kWindows;
      double sw = 0, st = 0, se_ = 0;
      for (size_t i = a; i < b; ++i) sw += c.weight[i], st += c.weight[i] * c.t[i], se_ += c.weight[i] * c.measured[i];
      const double tm = st / sw, em = se_ / sw;
      double stt = 0, ste = 0;
      for (size_t i = a; i < b; ++i)
        stt += c.weight[i] * (c.t[i] - tm) * (c.t[i] - tm), ste += c.weight[i] * (c.t[i] - tm) * (c.measured[i] - em);
      rate[w] = ste / stt;
      double chi = 0;
      for (size_t i = a; i < b; ++i) chi += c.weight[i] * std::pow(c.measured[i] - em - rate[w] * (c.t[i] - tm), 2);
      se[w] = std::sqrt(std::max(1.0, chi / double(b - a - 2)) / stt);  // never below the noise model's
    }
    int lo = 1;
    for (int w = 2; w < kWindows - 1; ++w)
      if (rate[w] < rate[lo]) lo = w;
    const int last = kWindows - 1;
    const double z = (rate[last] - rate[lo]) / std::hypot(se[last], se[lo]);
    if (z > s.late_acceleration_z) {
      s.late_acceleration_z = z, s.late_acceleration_curve = c.name;
      s.late_rate_ratio = rate[lo] > 0 ? rate[last] / rate[lo] : kNaN;
    }
  }
  if (!std::isfinite(s.late_acceleration_z)) s.late_acceleration_z = kNaN;
}

double bic(double chi2, size_t n, size_t k) { return double(n) * std::log(chi2 / double(n)) + double(k) * std::log(double(n)); }

// The two-Kelvin linear viscoelastic model fitted to the loading phases and its Boltzmann prediction of the
// recovery.
void recovery_statistics(const FitData& d, Statistics& s) {
  const FitData L = loading_phases(d);
  const std::vector<char> all(L.curves.size(), 1);
  const StartInfo info = start_info(L, all);
  const auto models = make_candidate_models();
  const MacroModel& spectrum = *models[2];
  const FitResult two = fit_model(spectrum, L, all, spectrum.starts(L, info));

  std::vector<std::vector<double>> pred;
  predict_all(spectrum, d, two.value, pred);
  double excess = 0, predicted = 0, var = 0;
  size_t n = 0;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const FitCurve& c = d.curves[k];
    if (!c.has_recovery()) continue;
    const size_t a = c.recovery_begin + (c.size() - c.recovery_begin) * 8 / 10;
    for (size_t i = a; i < c.size(); ++i)
      excess += c.measured[i] - pred[k][i], predicted += pred[k][i], var += 1 / c.weight[i], ++n;
  }
  s.has_recovery = n > 0;
  if (!n) {
    s.recovery_excess = s.recovery_excess_rel = s.recovery_excess_z = kNaN;
    return;
  }
  s.recovery_excess = excess / double(n);
  s.recovery_excess_rel = predicted != 0 ? excess / predicted : kNaN;
  s.recovery_excess_z = excess / std::sqrt(var);
}

}  // namespace

FitData loading_phases(const FitData& d) {
  FitData L = d;
  for (auto& c : L.curves) {
    const size_t n = c.load_end;
    for (auto* v : {&c.t, &c.stress, &c.measured, &c.simulated, &c.weight}) v->resize(n);
    c.recovery_begin = n;
  }
  return L;
}

Statistics describe(const FitData& d, const FitResult& burgers, const FitResult& spectrum) {
  Statistics s;
  scaling_statistics(d, s);
  s.spectrum_delta_bic = bic(burgers.chi2, burgers.points, 4 * d.groups()) - bic(spectrum.chi2, spectrum.points, 6 * d.groups());
  nonlinearity_statistics(d, s);
  tertiary_statistics(d, s);
  recovery_statistics(d, s);
  return s;
}

}  // namespace creepdem::diagnose
