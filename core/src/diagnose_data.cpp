// Pairing measured with simulated curves and bringing the simulated strain onto the measured times.
#include <creepdem/diagnose_data.hpp>
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

namespace creepdem::diagnose {
namespace {

std::string at(const std::string& label, const Curve& c, size_t row) {
  if (row < c.line.size()) return fmt::format("{}:{}", label, c.line[row]);
  return fmt::format("{} (curve '{}', row {})", label, c.name, row + 1);
}

double largest_abs(const std::vector<double>& v, size_t* where = nullptr) {
  double m = 0;
  for (size_t i = 0; i < v.size(); ++i)
    if (std::abs(v[i]) > m) m = std::abs(v[i]), where ? (void)(*where = i) : (void)0;
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The simulated strain at measured time t (measured stress s_meas): linear interpolation between the simulated
// samples around t, except across a stress step (the two samples' stresses differ by > 10% of the load): then
// from the side whose stress matches the measured one, extrapolating that side's two nearest samples. A
// measured time outside the simulated range by more than one simulated sample interval is an error.
double simulated_at(const Curve& s, double t, double s_meas, double load, const std::string& where_meas,
                    const std::string& sim_label) {
  const size_t n = s.size();
  const double step_tol = 0.1 * load;
  auto same = [&](size_t a, size_t b) { return std::abs(s.stress_mpa[a] - s.stress_mpa[b]) <= step_tol; };
  auto line_through = [&](size_t a, size_t b) {  // value at t of the line through samples a and b
    const double f = (t - s.time_s[a]) / (s.time_s[b] - s.time_s[a]);
    return s.strain[a] + f * (s.strain[b] - s.strain[a]);
  };
  // From the side of sample k only: its neighbour on the same side (away from the step) if at the same stress.
  auto one_side = [&](size_t k, bool look_back) {
    if (look_back && k >= 1 && same(k - 1, k)) return line_through(k - 1, k);
    if (!look_back && k + 1 < n && same(k, k + 1)) return line_through(k, k + 1);
    return s.strain[k];
  };
  const size_t j = size_t(std::lower_bound(s.time_s.begin(), s.time_s.end(), t) - s.time_s.begin());
  if (j < n && s.time_s[j] == t) return s.strain[j];
  if (j == 0 || j == n) {
    const size_t k = j == 0 ? 0 : n - 1;
    const double gap = n >= 2 ? (j == 0 ? s.time_s[1] - s.time_s[0] : s.time_s[n - 1] - s.time_s[n - 2]) : 0.0;
    if (std::abs(t - s.time_s[k]) > gap * (1 + 1e-9))
      throw Error(fmt::format("{}: time {} s lies outside the simulated curve '{}' ({} to {} s in {})", where_meas, t,
                              s.name, s.time_s.front(), s.time_s.back(), sim_label));
    return one_side(k, j == n);
  }
  const size_t a = j - 1, b = j;
  if (same(a, b)) return line_through(a, b);
  const bool side_a = std::abs(s.stress_mpa[a] - s_meas) <= std::abs(s.stress_mpa[b] - s_meas);
  return side_a ? one_side(a, true) : one_side(b, false);
}

// Loading phase and recovery of a curve (see FitCurve).
void find_phases(FitCurve& c) {
  const size_t n = c.size();
  size_t first = n, last = 0;
  for (size_t i = 0; i < n; ++i)
    if (std::abs(c.stress[i]) >= 0.9 * c.load_mpa) first = std::min(first, i), last = i;
  c.load_begin = first, c.load_end = last + 1;
  c.recovery_begin = n;
  for (size_t i = c.load_end; i < n; ++i)
    if (std::abs(c.stress[i]) <= 0.2 * c.load_mpa) {
      c.recovery_begin = i;
      break;
    }
  // Recovery must run to the end at low stress; a reload after it is not a recovery the models test.
  for (size_t i = c.recovery_begin; i < n; ++i)
    if (std::abs(c.stress[i]) > 0.2 * c.load_mpa) {
      c.recovery_begin = n;
      break;
    }
}

// The simulated curve at every measured time of m.
std::vector<double> aligned(const Curve& s, const Curve& m, double load, const std::string& measured_label,
                            const std::string& simulated_label) {
  std::vector<double> out(m.size());
  for (size_t i = 0; i < m.size(); ++i)
    out[i] = simulated_at(s, m.time_s[i], m.stress_mpa[i], load, at(measured_label, m, i), simulated_label);
  return out;
}

FitCurve as_fit_curve(const Curve& c, double load) {  // for the noise estimate of the simulated curves
  FitCurve f;
  f.t = c.time_s, f.stress = c.stress_mpa, f.measured = c.strain, f.load_mpa = load;
  return f;
}

}  // namespace

std::vector<double> smooth_trend(const Curve& c, double load_mpa) {
  std::vector<double> out = c.strain;
  const size_t n = c.size();
  size_t a = 0;
  while (a < n) {
    size_t b = a + 1;
    while (b < n && std::abs(c.stress_mpa[b] - c.stress_mpa[a]) <= 0.1 * load_mpa) ++b;
    const size_t len = b - a;
    if (len >= 12) {
      const double T = c.time_s[b - 1] - c.time_s[a], dt = (c.time_s[a + 1] - c.time_s[a]);
      const int m = int(std::min<size_t>(6, len / 6));
      Eigen::MatrixXd X(Eigen::Index(len), 2 + m);
      Eigen::VectorXd y(static_cast<Eigen::Index>(len));
      for (size_t i = a; i < b; ++i) {
        const double tp = c.time_s[i] - c.time_s[a];
        const Eigen::Index r = Eigen::Index(i - a);
        X(r, 0) = 1, X(r, 1) = tp / T;
        for (int j = 0; j < m; ++j) {
          const double tau = std::max(dt, T / 1000) * std::pow(T / std::max(dt, T / 1000), double(j) / std::max(1, m - 1));
          X(r, 2 + j) = 1 - std::exp(-tp / tau);
        }
        y[r] = c.strain[i];
      }
      const Eigen::VectorXd coef = X.colPivHouseholderQr().solve(y);
      const Eigen::VectorXd fit = X * coef;
      for (size_t i = a; i < b; ++i) out[i] = fit[Eigen::Index(i - a)];
    }
    a = b;
  }
  return out;
}

double NoiseModel::sd(double strain) const { return std::sqrt(abs * abs + rel * rel * strain * strain); }

size_t FitData::points() const {
  size_t n = 0;
  for (const auto& c : curves) n += c.size();
  return n;
}

// Replaces the simulated values by their trend when the simulation has a scatter of its own (above 1% of the
// measurement's in sd) and the trend is consistent with it (RMS(raw - trend) <= 1.5 x that scatter). Even a
// scatter of 0.1% against 1% measurement noise adds ~1% to the chi-square of every model that uses the
// simulation, which over 1000 samples is as large as the BIC penalty of the parameters the others have.
void use_simulated_trend(FitData& d, const std::vector<Curve>& measured, const std::vector<Curve>& simulated,
                         const std::string& measured_label, const std::string& simulated_label) {
  std::map<std::string, const Curve*> sim_of;
  for (const auto& s : simulated) sim_of[s.name] = &s;
  std::vector<FitCurve> sims;
  for (size_t k = 0; k < d.curves.size(); ++k) sims.push_back(as_fit_curve(*sim_of[d.curves[k].name], d.curves[k].load_mpa));
  d.simulated_noise = estimate_noise(sims);
  double var_sim = 0, var_meas = 0;
  for (const auto& c : d.curves)
    for (size_t i = 0; i < c.size(); ++i)
      var_sim += std::pow(d.simulated_noise.sd(c.simulated_raw[i]), 2), var_meas += std::pow(d.noise.sd(c.measured[i]), 2);
  if (!(var_sim > 1e-4 * var_meas)) return;  // scatter below 1% of the measurement's: nothing to remove
  std::vector<Curve> trends;
  double q = 0;
  size_t n = 0;
  for (const auto& c : d.curves) {
    Curve t = *sim_of[c.name];
    const auto trend = smooth_trend(t, c.load_mpa);
    for (size_t i = 0; i < t.size(); ++i) q += std::pow((t.strain[i] - trend[i]) / d.simulated_noise.sd(t.strain[i]), 2), ++n;
    t.strain = trend;
    trends.push_back(std::move(t));
  }
  d.smoothing_rms_over_noise = std::sqrt(q / double(n));
  if (!(d.smoothing_rms_over_noise <= 1.5)) return;
  d.simulated_smoothed = true;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const Curve& m = find_curve(measured, d.curves[k].name, measured_label);
    d.curves[k].simulated = aligned(trends[k], m, d.curves[k].load_mpa, measured_label, simulated_label);
  }
}

FitData prepare_data(const std::vector<Curve>& measured, const std::vector<Curve>& simulated,
                     const std::string& measured_label, const std::string& simulated_label) {
  if (measured.empty()) throw Error(fmt::format("{}: no curves", measured_label));
  std::set<std::string> measured_names;
  for (const auto& m : measured) measured_names.insert(m.name);
  for (const auto& s : simulated)
    if (!measured_names.count(s.name))
      throw Error(fmt::format("{}: curve '{}' is not in the measured file {}", at(simulated_label, s, 0), s.name,
                              measured_label));
  std::map<std::string, const Curve*> sim_of;
  for (const auto& s : simulated) sim_of[s.name] = &s;

  FitData d;
  d.sigma_ref = 0, d.t_ref = 0;
  std::map<long, int> group_of;  // temperature in half degrees -> group
  for (const auto& m : measured) {
    const auto it = sim_of.find(m.name);
    if (it == sim_of.end())
      throw Error(fmt::format("{}: curve '{}' is not in the simulated file {}", at(measured_label, m, 0), m.name,
                              simulated_label));
    const Curve& s = *it->second;
    FitCurve c;
    c.name = m.name;
    c.first_line = m.line.empty() ? 0 : m.line.front();
    size_t peak_m = 0, peak_s = 0;
    c.load_mpa = largest_abs(m.stress_mpa, &peak_m);
    const double load_s = largest_abs(s.stress_mpa, &peak_s);
    if (c.load_mpa <= 0) throw Error(fmt::format("{}: curve '{}' is never loaded (stress 0 throughout)",
                                                 at(measured_label, m, 0), m.name));
    if (std::abs(load_s - c.load_mpa) > 0.05 * c.load_mpa)
      throw Error(fmt::format("curve '{}': the measured loading stress is {} MPa ({}) but the simulated one {} MPa ({})",
                              m.name, c.load_mpa, at(measured_label, m, peak_m), load_s,
                              at(simulated_label, s, peak_s)));
    c.temperature_c = median(m.temperature_c);
    c.history_start_s = std::min(0.0, m.time_s.front());
    c.t = m.time_s, c.stress = m.stress_mpa, c.measured = m.strain;
    c.simulated_raw = aligned(s, m, c.load_mpa, measured_label, simulated_label);
    c.simulated = c.simulated_raw;
    for (size_t i = 0; i < m.size(); ++i) {
      const double t_next = i + 1 < m.size() ? m.time_s[i + 1] : m.time_s[i];
      if (std::abs(m.stress_mpa[i]) >= 0.5 * c.load_mpa) c.load_duration_s += t_next - m.time_s[i];
    }
    if (c.load_duration_s <= 0) c.load_duration_s = std::max(m.time_s.back() - c.history_start_s, 1e-9);
    find_phases(c);
    const long key = std::lround(2 * c.temperature_c);
    const auto [g, added] = group_of.emplace(key, int(d.group_temperature_c.size()));
    if (added) d.group_temperature_c.push_back(0.5 * double(key));
    c.group = g->second;
    d.sigma_ref = std::max(d.sigma_ref, c.load_mpa);
    d.t_ref = std::max(d.t_ref, c.load_duration_s);
    d.curves.push_back(std::move(c));
  }
  d.noise = estimate_noise(d.curves);
  use_simulated_trend(d, measured, simulated, measured_label, simulated_label);
  // Weights from the measured trend, not from the measured values: a weight that depends on a sample's own
  // noise biases every fit (samples that came out high would weigh less: about -2 rel^2, one standard error
  // of a scale factor fitted to a thousand samples).
  for (size_t k = 0; k < d.curves.size(); ++k) {
    FitCurve& c = d.curves[k];
    const auto trend = smooth_trend(measured[k], c.load_mpa);
    c.weight.resize(c.size());
    for (size_t i = 0; i < c.size(); ++i) c.weight[i] = 1.0 / std::pow(d.noise.sd(trend[i]), 2);
  }
  return d;
}

}  // namespace creepdem::diagnose
