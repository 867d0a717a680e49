// Extended macro models beyond linear viscoelasticity: Cross-type dashpots (stress_nonlinearity), Kachanov
// damage (tertiary_damage) and an irrecoverable strain-hardening element (viscoplastic_flow). Each is
// stepped sample to sample under the constant stress of an interval; the Cross dashpot and the damage
// variable have closed forms for that, the Kelvin element under a growing effective stress is sub-stepped.
#include <creepdem/diagnose_models_nonlinear.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace creepdem::diagnose {
namespace {

constexpr double kMinHardening = 0.25;

std::vector<ParamSpec> burgers_specs() {
  return {{"E1", "MPa", "Maxwell spring"},
          {"eta1", "MPa*s", "Maxwell dashpot"},
          {"E2", "MPa", "Kelvin spring"},
          {"tau2", "s", "Kelvin retardation time eta2/E2"}};
}

// Every group's Burger's start followed by `extra`, once per set of extras.
std::vector<std::vector<double>> with_extras(const StartInfo& s, const std::vector<std::vector<double>>& extras) {
  std::vector<std::vector<double>> out;
  for (const auto& e : extras) {
    std::vector<double> p;
    for (const auto& b : s.group) {
      p.insert(p.end(), {b.E1, b.eta1, b.E2, b.tau2});
      p.insert(p.end(), e.begin(), e.end());
    }
    out.push_back(p);
  }
  return out;
}

class CrossModel : public MacroModel {
 public:
  std::string cause() const override { return "stress_nonlinearity"; }
  std::string name() const override { return "cross_burgers"; }
  std::string description() const override {
    return "Burger's body with Cross-type dashpots, rate = (s/eta)(1 + (s/sc)^(n-1)): Newtonian (viscosity eta) "
           "below sc, power law of exponent n above (Maxwell sc1, Kelvin sc2, one n; DEM: the burgers_powerlaw "
           "contact, whose Norton dashpots are this law without its Newtonian floor)";
  }
  std::vector<ParamSpec> group_params() const override {
    auto p = burgers_specs();
    p.push_back({"sc1", "MPa", "Maxwell dashpot's crossover stress (large: linear)"});
    p.push_back({"sc2", "MPa", "Kelvin dashpot's crossover stress (large: linear)"});
    // n >= 1.01: the closed form loses digits as n -> 1 (where the law is linear, viscosity eta/2).
    p.push_back({"n", "1", "stress exponent above the crossover", Transform::positive, 1.01});
    return p;
  }
  // The Kelvin dashpot relaxes as dx/dt = -(x/tau)(1 + x^a) (x = |s_d|/sc2, a = n - 1), which with u = x^a
  // has r = u/(1+u) = r0 exp(-a t/tau) exactly: r is the state while the stress stays the same, and one
  // pow per sample turns it back into the Kelvin strain.
  void predict(const FitCurve& c, const FitData&, const double*, const double* g, double* out) const override {
    const double E1 = g[0], eta1 = g[1], E2 = g[2], tau2 = g[3], sc1 = g[4], sc2 = g[5], a = g[6] - 1;
    double flow = 0, kelvin = 0, t_prev = c.history_start_s;
    double s_last = std::numeric_limits<double>::quiet_NaN(), flow_rate = 0, r = 0, sign = 0;
    DecayCache decay;
    for (size_t i = 0; i < c.size(); ++i) {
      const double s = i == 0 ? c.stress[0] : c.stress[i - 1], dt = c.t[i] - t_prev;
      if (!(s == s_last)) {  // new stress: restart the closed forms from the current state
        flow_rate = s / eta1 * (1 + std::pow(std::abs(s) / sc1, a));
        const double sd = s - E2 * kelvin, u = std::pow(std::abs(sd) / sc2, a);
        r = u / (1 + u), sign = sd < 0 ? -1.0 : 1.0, s_last = s;
      }
      flow += flow_rate * dt;
      r *= decay(a * dt, tau2);
      const double x = r > 0 ? std::pow(r / (1 - r), 1 / a) : 0.0;
      kelvin = (s - sign * x * sc2) / E2;
      out[i] = c.stress[i] / E1 + flow + kelvin;
      t_prev = c.t[i];
    }
  }
  std::vector<std::vector<double>> starts(const FitData& d, const StartInfo& s) const override {
    const double r = d.sigma_ref;
    return with_extras(s, {{3 * r, 3 * r, 2.0}, {r, 3 * r, 2.0}, {3 * r, r, 2.0}, {0.5 * r, 0.5 * r, 2.5}});
  }
};

class DamageModel : public MacroModel {
 public:
  std::string cause() const override { return "tertiary_damage"; }
  std::string name() const override { return "damage_burgers"; }
  std::string description() const override {
    return "Burger's body under Kachanov damage: every element carries the effective stress s/(1-D), "
           "dD/dt = A (s/(1-D))^chi (DEM: the burgers_damage contact, the same law per contact)";
  }
  std::vector<ParamSpec> group_params() const override {
    auto p = burgers_specs();
    p.push_back({"t_rupture", "s", "time to rupture at the reference (highest) stress from D = 0"});
    p.push_back({"chi", "1", "damage stress exponent"});
    return p;
  }
  void predict(const FitCurve& c, const FitData& d, const double*, const double* g, double* out) const override {
    const double E1 = g[0], eta1 = g[1], E2 = g[2], tau2 = g[3], t_r = g[4], chi = g[5], sr = d.sigma_ref;
    // y = 1 - D; y^(chi+1) falls linearly in time at constant stress. y stays above 0.05 (D <= 0.95): a fit
    // that ruptures a specimen early then sees a large but finite misfit instead of infinities.
    const double e = chi + 1, Y_floor = std::pow(0.05, e);
    double Y = 1, y = 1, flow = 0, kelvin = 0, t_prev = c.history_start_s, s_prev = 0, rate = 0;
    DecayCache decay;
    for (size_t i = 0; i < c.size(); ++i) {
      const double s = i == 0 ? c.stress[0] : c.stress[i - 1], dt = c.t[i] - t_prev;
      if (s != s_prev || i == 0) rate = s == 0 ? 0.0 : std::pow(std::abs(s) / sr, chi) / t_r, s_prev = s;
      if (dt > 0 && rate > 0 && Y > Y_floor) {
        const double Y1 = std::max(Y - rate * dt, Y_floor), y1 = std::pow(Y1, 1 / e);
        // Sub-steps so that y changes by at most ~2% in each; trapezoidal effective stress in each.
        const int m = 1 + int(std::min(63.0, 50 * (y - y1) / y1));
        const double h = dt / m, dk = decay(h, tau2);
        double ya = y;
        for (int j = 1; j <= m; ++j) {
          const double yb = j == m ? y1 : std::pow(Y - (Y - Y1) * j / m, 1 / e);
          const double se = 0.5 * s * (1 / ya + 1 / yb);
          flow += se * h / eta1;
          kelvin = se / E2 + (kelvin - se / E2) * dk;
          ya = yb;
        }
        Y = Y1, y = y1;
      } else if (dt > 0) {
        const double se = s / y;
        flow += se * dt / eta1;
        kelvin = se / E2 + (kelvin - se / E2) * decay(dt, tau2);
      }
      out[i] = c.stress[i] / (y * E1) + flow + kelvin;
      t_prev = c.t[i];
    }
  }
  std::vector<std::vector<double>> starts(const FitData& d, const StartInfo& s) const override {
    std::vector<std::vector<double>> extras;
    for (double f : {1.3, 2.5, 6.0})
      for (double chi : {2.0, 5.0}) extras.push_back({f * d.t_ref, chi});
    return with_extras(s, extras);
  }
};

class ViscoplasticModel : public MacroModel {
 public:
  std::string cause() const override { return "viscoplastic_flow"; }
  std::string name() const override { return "viscoplastic_burgers"; }
  std::string description() const override {
    return "Burger's body in series with a strain-hardening viscoplastic element (flows under compression, never "
           "recovers; DEM: the burgers_viscoplastic contact, whose Bingham slider does not harden)";
  }
  std::vector<ParamSpec> group_params() const override {
    auto p = burgers_specs();
    p.push_back({"eps_vp", "1", "viscoplastic strain after the reference time at the reference stress"});
    p.push_back({"m", "1", "viscoplastic stress exponent"});
    // q >= 0.25 (strain ~ t^p, p <= 0.8): the element hardens. With q -> 0 it would be a Norton dashpot, i.e.
    // nonlinear viscous flow at a constant rate, which is stress_nonlinearity's, not an irrecoverable element.
    p.push_back({"q", "1", "strain-hardening exponent (strain ~ t^(1/(1+q)) at constant stress)", Transform::positive,
                 kMinHardening});
    return p;
  }
  void predict(const FitCurve& c, const FitData& d, const double*, const double* g, double* out) const override {
    const double E1 = g[0], eta1 = g[1], E2 = g[2], tau2 = g[3], ea = g[4], m = g[5], q = g[6];
    const double e = 1 + q, rate0 = std::pow(ea, e) / d.t_ref;
    double flow = 0, kelvin = 0, vp = 0, t_prev = c.history_start_s;
    DecayCache decay;
    for (size_t i = 0; i < c.size(); ++i) {
      const double s = i == 0 ? c.stress[0] : c.stress[i - 1], dt = c.t[i] - t_prev;
      flow += s * dt / eta1;
      kelvin = s / E2 + (kelvin - s / E2) * decay(dt, tau2);
      if (s > 0 && dt > 0) vp = std::pow(std::pow(vp, e) + rate0 * std::pow(s / d.sigma_ref, m) * dt, 1 / e);
      out[i] = c.stress[i] / E1 + flow + kelvin + vp;
      t_prev = c.t[i];
    }
  }
  std::vector<std::vector<double>> starts(const FitData&, const StartInfo& s) const override {
    std::vector<std::vector<double>> extras;
    for (double f : {0.05, 0.2})
      for (double q : {1.0, 3.0}) extras.push_back({f * s.strain_ref, 1.0, q});
    return with_extras(s, extras);
  }
};

}  // namespace

std::unique_ptr<MacroModel> make_cross_model() { return std::make_unique<CrossModel>(); }
std::unique_ptr<MacroModel> make_damage_model() { return std::make_unique<DamageModel>(); }
std::unique_ptr<MacroModel> make_viscoplastic_model() { return std::make_unique<ViscoplasticModel>(); }

}  // namespace creepdem::diagnose
