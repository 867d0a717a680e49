// Linear macro models: the simulation as is (none), the simulation times one factor (micro_macro_scaling), the
// Burger's body and the generalised Burger's body with two Kelvin elements (retardation_spectrum). The last two
// are stepped sample to sample with the exact update of each element under the constant stress of an
// interval, so any stress history is Boltzmann-superposed exactly.
#include <creepdem/diagnose_models.hpp>
#include <creepdem/diagnose_models_nonlinear.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace creepdem::diagnose {
namespace {

// Maxwell spring + dashpot in series with `K` Kelvin elements. p = [E1, eta1, (E_i, tau_i)...].
template <int K>
void predict_generalised(const FitCurve& c, const double* p, double* out) {
  double flow = 0, kelvin[K] = {};
  DecayCache decay[K];
  double t_prev = c.history_start_s;
  for (size_t i = 0; i < c.size(); ++i) {
    const double s = i == 0 ? c.stress[0] : c.stress[i - 1];  // stress over (t_prev, t_i)
    const double dt = c.t[i] - t_prev;
    flow += s * dt / p[1];
    double sum = 0;
    for (int k = 0; k < K; ++k) {
      const double E = p[2 + 2 * k], tau = p[3 + 2 * k], eq = s / E;
      kelvin[k] = eq + (kelvin[k] - eq) * decay[k](dt, tau);
      sum += kelvin[k];
    }
    out[i] = c.stress[i] / p[0] + flow + sum;
    t_prev = c.t[i];
  }
}

std::vector<ParamSpec> burgers_specs() {
  return {{"E1", "MPa", "Maxwell spring (instantaneous modulus)"},
          {"eta1", "MPa*s", "Maxwell dashpot (steady flow)"},
          {"E2", "MPa", "Kelvin spring (retarded modulus)"},
          {"tau2", "s", "Kelvin retardation time eta2/E2"}};
}

class NoneModel : public MacroModel {
 public:
  std::string cause() const override { return "none"; }
  std::string name() const override { return "simulation"; }
  std::string description() const override { return "the simulated curves as they are (nothing fitted)"; }
  void predict(const FitCurve& c, const FitData&, const double*, const double*, double* out) const override {
    std::copy(c.simulated.begin(), c.simulated.end(), out);
  }
  std::vector<std::vector<double>> starts(const FitData&, const StartInfo&) const override { return {{}}; }
};

class ScalingModel : public MacroModel {
 public:
  std::string cause() const override { return "micro_macro_scaling"; }
  std::string name() const override { return "scaled_simulation"; }
  std::string description() const override {
    return "the simulated curves times one factor for all curves (a wrong micro-macro conversion: rescale the "
           "contact stiffnesses and viscosities by 1/factor)";
  }
  std::vector<ParamSpec> shared_params() const override {
    return {{"factor", "1", "measured / simulated strain", Transform::positive}};
  }
  void predict(const FitCurve& c, const FitData&, const double* shared, const double*, double* out) const override {
    for (size_t i = 0; i < c.size(); ++i) out[i] = shared[0] * c.simulated[i];
  }
  std::vector<std::vector<double>> starts(const FitData&, const StartInfo&) const override { return {{1.0}}; }
};

class BurgersModel : public MacroModel {
 public:
  std::string cause() const override { return "none"; }
  std::string name() const override { return "burgers"; }
  std::string description() const override { return "Burger's body (Maxwell + one Kelvin element)"; }
  std::vector<ParamSpec> group_params() const override { return burgers_specs(); }
  void predict(const FitCurve& c, const FitData&, const double*, const double* g, double* out) const override {
    predict_generalised<1>(c, g, out);
  }
  std::vector<std::vector<double>> starts(const FitData&, const StartInfo& s) const override {
    std::vector<std::vector<double>> out;
    for (double f : {1.0, 3.0, 1.0 / 3.0}) {
      std::vector<double> p;
      for (const auto& b : s.group) p.insert(p.end(), {b.E1, b.eta1, b.E2, b.tau2 * f});
      out.push_back(p);
    }
    return out;
  }
};

class SpectrumModel : public MacroModel {
 public:
  std::string cause() const override { return "retardation_spectrum"; }
  std::string name() const override { return "generalised_burgers_2k"; }
  std::string description() const override {
    return "generalised Burger's body: Maxwell + two Kelvin elements (a Prony series of retardation times; DEM: "
           "the burgers_prony contact, up to four Kelvin bodies per direction)";
  }
  std::vector<ParamSpec> group_params() const override {
    return {{"E1", "MPa", "Maxwell spring"},
            {"eta1", "MPa*s", "Maxwell dashpot"},
            {"E2a", "MPa", "Kelvin spring a"},
            {"tau2a", "s", "retardation time a"},
            {"E2b", "MPa", "Kelvin spring b"},
            {"tau2b", "s", "retardation time b"}};
  }
  void predict(const FitCurve& c, const FitData&, const double*, const double* g, double* out) const override {
    predict_generalised<2>(c, g, out);
  }
  // The one Kelvin element split in two, the second a decade or a half decade faster or slower.
  std::vector<std::vector<double>> starts(const FitData&, const StartInfo& s) const override {
    std::vector<std::vector<double>> out;
    for (double f : {0.1, 0.3, 3.0, 10.0})
      for (double w : {0.7, 0.4}) {
        std::vector<double> p;
        for (const auto& b : s.group) p.insert(p.end(), {b.E1, b.eta1, b.E2 / w, b.tau2, b.E2 / (1 - w), b.tau2 * f});
        out.push_back(p);
      }
    return out;
  }
};

// Least-squares slope and intercept of y on x.
std::pair<double, double> line_fit(const std::vector<double>& x, const std::vector<double>& y) {
  const double n = double(x.size());
  const double mx = std::accumulate(x.begin(), x.end(), 0.0) / n, my = std::accumulate(y.begin(), y.end(), 0.0) / n;
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) sxy += (x[i] - mx) * (y[i] - my), sxx += (x[i] - mx) * (x[i] - mx);
  const double slope = sxx > 0 ? sxy / sxx : 0.0;
  return {slope, my - slope * mx};
}

double geometric_mean(const std::vector<double>& v, double fallback) {
  double s = 0;
  size_t n = 0;
  for (double x : v)
    if (x > 0 && std::isfinite(x)) s += std::log(x), ++n;
  return n ? std::exp(s / double(n)) : fallback;
}

}  // namespace

std::unique_ptr<MacroModel> make_burgers_model() { return std::make_unique<BurgersModel>(); }

std::vector<std::unique_ptr<MacroModel>> make_candidate_models() {
  std::vector<std::unique_ptr<MacroModel>> m;
  m.push_back(std::make_unique<NoneModel>());
  m.push_back(std::make_unique<ScalingModel>());
  m.push_back(std::make_unique<SpectrumModel>());
  m.push_back(make_cross_model());
  m.push_back(make_damage_model());
  m.push_back(make_viscoplastic_model());
  return m;
}

Burgers burgers_guess(const FitData& d, int group, const std::vector<char>& use_curve, bool use_simulated) {
  std::vector<double> E1, eta1, E2, tau;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const FitCurve& c = d.curves[k];
    if (c.group != group || !use_curve[k] || c.load_end < c.load_begin + 4) continue;
    const auto& e = use_simulated ? c.simulated : c.measured;
    const double t0 = c.load_begin == 0 ? c.history_start_s : c.t[c.load_begin];
    const double T = c.t[c.load_end - 1] - t0;
    const double sigma = c.load_mpa;
    const double J0 = e[c.load_begin] / sigma, Jend = e[c.load_end - 1] / sigma;
    std::vector<double> x, y;
    for (size_t i = c.load_begin + (c.load_end - c.load_begin) * 3 / 4; i < c.load_end; ++i)
      x.push_back(c.t[i] - t0), y.push_back(e[i] / sigma);
    const double slope = x.size() >= 2 ? line_fit(x, y).first : 0.0;
    double JK = Jend - J0 - std::max(slope, 0.0) * T;
    if (!(JK > 0.05 * Jend)) JK = 0.3 * Jend;
    double t63 = T / 4;
    for (size_t i = c.load_begin; i < c.load_end; ++i)
      if (e[i] / sigma - J0 - std::max(slope, 0.0) * (c.t[i] - t0) >= 0.632 * JK) {
        t63 = c.t[i] - t0;
        break;
      }
    E1.push_back(1 / J0);
    eta1.push_back(slope > 0 ? 1 / slope : 100 * T / Jend);
    E2.push_back(1 / JK);
    tau.push_back(std::clamp(t63, T / 200, T));
  }
  Burgers b;
  b.E1 = geometric_mean(E1, 1e3);
  b.eta1 = geometric_mean(eta1, 1e7);
  b.E2 = geometric_mean(E2, 1e3);
  b.tau2 = geometric_mean(tau, d.t_ref / 5);
  return b;
}

void predict_all(const MacroModel& m, const FitData& d, const std::vector<double>& p,
                 std::vector<std::vector<double>>& out) {
  const size_t ns = m.shared_params().size(), ng = m.group_params().size();
  out.resize(d.curves.size());
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const FitCurve& c = d.curves[k];
    out[k].resize(c.size());
    m.predict(c, d, p.data(), p.data() + ns + ng * size_t(c.group), out[k].data());
  }
}

}  // namespace creepdem::diagnose
