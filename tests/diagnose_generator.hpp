// The hidden-effect generator for the diagnosis tests: "measured" creep curves from a base Burger's material
// (mixture level) plus one hidden effect, with realistic noise, at several stress levels, loading then
// recovery; and the matching "simulated" curves (the base Burger's prediction, as a DEM run of Burger's
// contacts gives to a good approximation, with a little DEM scatter). The diagnosis never sees the Draw's
// effect or magnitude: only the two curve sets.
//
// The hidden effects are physical laws chosen independently of the diagnosis's extended models, so that a
// test checks that the diagnosis recognises a cause, not that it refits its own formula:
//   none          nothing hidden.
//   scaling       measured = f x base, f in [1/1.5, 1/1.15] or [1.15, 1.5] (a micro-macro conversion off by 15-50%).
//   spectrum      a second Kelvin element, retardation time 10^(+-[0.5, 1]) x tau2 (within [3 dt, 2 t_load]),
//                 compliance 0.25-0.6 x 1/E2 (DEM studies report underestimated primary creep).
//   nonlinearity  stress-thinning dashpots, rate = (s/eta) g(s) / g(s_mid) (the middle curve matches the base),
//                 a third of the draws each: Eyring, g = sinh(s/s0)/(s/s0), s0 in [0.25, 0.5] MPa; Cross-type,
//                 g = 1 + (s/sc)^(n-1), sc in [0.3, 0.6] MPa, n in [2, 3]; power law, g = s^(n-1), n in
//                 [1.5, 2.5]. The viscous compliance at 0.8 MPa is 1.3-2.9 x that at 0.4 MPa.
//   tertiary      Kachanov-Rabotnov damage on every element, dD/dt = A s^chi / (1-D)^phi, chi in [2, 5],
//                 phi = chi + [-1, 1], rupture at the highest stress after 1.05-1.5 x the loading time.
//   viscoplastic  irrecoverable strain A (s/s_mid)^m [b + (1-b)(t_on/t_load)^p], with A = 0.1-0.3 of the base
//                 strain at the end of loading at the middle stress, m in [1, 2], p in [0.3, 0.7], b in [0, 0.3]
//                 (an instantaneous plastic part plus time hardening).
// Noise: Gaussian, sd = sqrt(abs^2 + (rel strain)^2), rel in [1, 2]%, abs in [2, 8]e-6; simulated: 0.1-0.3%.
#pragma once
#include <creepdem/curves.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

namespace creepdem::test {

enum class Effect { none, scaling, spectrum, nonlinearity, tertiary, viscoplastic };
inline constexpr Effect kEffects[] = {Effect::none,         Effect::scaling,  Effect::spectrum,
                                      Effect::nonlinearity, Effect::tertiary, Effect::viscoplastic};

inline const char* cause_of(Effect e) {
  switch (e) {
    case Effect::none: return "none";
    case Effect::scaling: return "micro_macro_scaling";
    case Effect::spectrum: return "retardation_spectrum";
    case Effect::nonlinearity: return "stress_nonlinearity";
    case Effect::tertiary: return "tertiary_damage";
    case Effect::viscoplastic: return "viscoplastic_flow";
  }
  return "?";
}

struct Protocol {
  std::vector<double> stresses_mpa = {0.4, 0.6, 0.8};
  std::vector<double> temperatures_c = {40};
  double t_load = 3600, t_recovery = 3600;  // s
  double dt = 0;                             // sample interval; 0: drawn from {15, 20, 30} s
  double sim_dt = 0;                         // simulated sample interval; 0: the measured one
  double sim_noise = -1;                     // relative scatter of the simulated curves; < 0: drawn in [0.1, 0.3]%
  double noise_scale = 1;                    // multiplies the measurement noise (rel and abs)
};

struct Draw {
  Effect effect = Effect::none;
  std::string description;        // the hidden effect and its magnitude, for messages
  double signal_to_noise = 0;     // RMS of (clean measured - simulated) / RMS noise sd
  double magnitude = 0;           // the effect's main parameter (scaling: the factor)
  double noise_rel = 0, noise_abs = 0;
  std::vector<Curve> measured, simulated;
};

namespace gen {

struct Burgers {
  double E1, eta1, E2, tau2;  // MPa, MPa*s, MPa, s
};

inline double uniform(std::mt19937_64& rng, double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

// The base material at 40 C (mixture level, cf. physics notes: eta1 ~ 4.4e6 MPa*s) shifted to temperature T:
// viscosities by 10^(-0.05 (T - 40)), moduli by 10^(-0.02 (T - 40)).
inline Burgers at_temperature(const Burgers& b40, double T) {
  const double av = std::pow(10.0, -0.05 * (T - 40)), am = std::pow(10.0, -0.02 * (T - 40));
  return {b40.E1 * am, b40.eta1 * av, b40.E2 * am, b40.tau2 * av / am};
}

// Strain of a Burger's body with extra Kelvin elements (E, tau) under a step load s on [0, t_load).
inline double linear_strain(const Burgers& b, double s, double t, double t_load,
                            const std::vector<std::pair<double, double>>& extra = {}) {
  auto J = [&](double u) {
    if (u < 0) return 0.0;
    double j = 1 / b.E1 + u / b.eta1 + (1 - std::exp(-u / b.tau2)) / b.E2;
    for (const auto& [E, tau] : extra) j += (1 - std::exp(-u / tau)) / E;
    return j;
  };
  return s * (J(t) - J(t - t_load));
}

// Nonlinear dashpots: rate = (s/eta) g(s) in both; integrates the Burger's body by RK4 at <= 1 s steps.
inline std::vector<double> nonlinear_strain(const Burgers& b, double s, const std::vector<double>& times,
                                            double t_load, const std::function<double(double)>& g) {
  const double eta2 = b.E2 * b.tau2;
  double flow = 0, kel = 0, t = 0;
  std::vector<double> out;
  auto advance = [&](double sig, double h) {
    auto rk = [&](double k) { const double sd = sig - b.E2 * k; return sd / eta2 * g(sd); };
    const double k1 = rk(kel), k2 = rk(kel + h / 2 * k1), k3 = rk(kel + h / 2 * k2), k4 = rk(kel + h * k3);
    kel += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    flow += sig / b.eta1 * g(sig) * h;
  };
  for (double ti : times) {
    while (t < ti - 1e-9) {
      const double edge = t < t_load ? std::min(ti, t_load) : ti;  // never step across the unloading
      const double h = std::min(1.0, edge - t);
      advance(t < t_load ? s : 0.0, h);
      t += h;
    }
    const double sig = ti < t_load ? s : 0.0;
    out.push_back(sig / b.E1 + flow + kel);
  }
  return out;
}

// Kachanov-Rabotnov damage on every element (effective stress s/y, y = 1 - D): y^(phi+1) = 1 - t/t_r(s) while
// loaded, frozen after; integrated at <= 1 s steps with the midpoint effective stress.
inline std::vector<double> damage_strain(const Burgers& b, double s, const std::vector<double>& times, double t_load,
                                         double t_rupture, double phi) {
  double flow = 0, kel = 0, t = 0, y = 1;
  auto y_at = [&](double u) { return std::pow(std::max(1 - std::min(u, t_load) / t_rupture, 1e-6), 1 / (phi + 1)); };
  std::vector<double> out;
  for (double ti : times) {
    while (t < ti - 1e-9) {
      const double edge = t < t_load ? std::min(ti, t_load) : ti;
      const double h = std::min(1.0, edge - t);
      const double sig = t < t_load ? s : 0.0, se = sig / y_at(t + h / 2);
      flow += se * h / b.eta1;
      kel = se / b.E2 + (kel - se / b.E2) * std::exp(-h / b.tau2);
      t += h;
    }
    y = y_at(ti);
    const double sig = ti < t_load ? s : 0.0;
    out.push_back(sig / (y * b.E1) + flow + kel);
  }
  return out;
}

}  // namespace gen

// One draw: the base material, the effect's magnitude, the noise and the sampling are all random.
inline Draw generate(Effect effect, std::mt19937_64& rng, const Protocol& P = {}) {
  using namespace gen;
  Draw d;
  d.effect = effect;
  const Burgers b40{uniform(rng, 400, 1000), std::exp(uniform(rng, std::log(2e6), std::log(8e6))),
                    uniform(rng, 200, 500), uniform(rng, 300, 900)};
  const double dt_choices[] = {15, 20, 30};
  const double dt = P.dt > 0 ? P.dt : dt_choices[std::uniform_int_distribution<int>(0, 2)(rng)];
  const double sim_dt = P.sim_dt > 0 ? P.sim_dt : dt;
  const double rel = P.noise_scale * uniform(rng, 0.01, 0.02), abs = P.noise_scale * uniform(rng, 2e-6, 8e-6),
               sim_rel = uniform(rng, 0.001, 0.003);
  const double sim_scatter = P.sim_noise >= 0 ? P.sim_noise : sim_rel;
  const double s_hi = P.stresses_mpa.back();
  const double s_mid = P.stresses_mpa[P.stresses_mpa.size() / 2];
  const double end = P.t_recovery > 0 ? P.t_load + P.t_recovery : P.t_load - 1e-6;  // creep only: no recovery row
  auto grid = [&](double h) {
    std::vector<double> t;
    for (double x = 0; x <= end + 1e-9; x += h) t.push_back(x);
    return t;
  };
  const std::vector<double> tm = grid(dt), ts = grid(sim_dt);

  // Effect parameters (shared by every curve and temperature).
  const double sign = uniform(rng, 0, 1) < 0.5 ? -1 : 1;
  const double f_scale = std::exp(sign * uniform(rng, std::log(1.15), std::log(1.5)));
  const double x_decades = sign * uniform(rng, 0.5, 1.0), x_q = uniform(rng, 0.25, 0.6);
  const int law = std::uniform_int_distribution<int>(0, 2)(rng);  // Eyring, Cross, power law
  const double s0 = uniform(rng, 0.25, 0.5), sc = uniform(rng, 0.3, 0.6), n_cross = uniform(rng, 2, 3),
               n_power = uniform(rng, 1.5, 2.5);
  const double chi = uniform(rng, 2, 5), phi = std::max(1.0, chi + uniform(rng, -1, 1)), tr_hi = uniform(rng, 1.05, 1.5);
  const double vp_f = uniform(rng, 0.1, 0.3), vp_m = uniform(rng, 1, 2), vp_p = uniform(rng, 0.3, 0.7),
               vp_b = uniform(rng, 0, 0.3);
  switch (effect) {
    case Effect::none: d.description = "none"; break;
    case Effect::scaling: d.description = "scaling factor " + std::to_string(f_scale); break;
    case Effect::spectrum:
      d.description = "extra Kelvin: tau x 10^" + std::to_string(x_decades) + ", compliance " + std::to_string(x_q) + "/E2";
      break;
    case Effect::nonlinearity:
      d.description = law == 0   ? "Eyring dashpots, s0 = " + std::to_string(s0) + " MPa"
                      : law == 1 ? "Cross dashpots, sc = " + std::to_string(sc) + " MPa, n = " + std::to_string(n_cross)
                                 : "power-law dashpots, n = " + std::to_string(n_power);
      break;
    case Effect::tertiary:
      d.description = "damage chi = " + std::to_string(chi) + ", phi = " + std::to_string(phi) + ", rupture at " +
                      std::to_string(tr_hi) + " x t_load";
      break;
    case Effect::viscoplastic:
      d.description = "viscoplastic " + std::to_string(vp_f) + " of strain, m = " + std::to_string(vp_m) +
                      ", p = " + std::to_string(vp_p) + ", b = " + std::to_string(vp_b);
      break;
  }

  std::normal_distribution<double> N(0, 1);
  double signal2 = 0, noise2 = 0;
  for (double T : P.temperatures_c) {
    const Burgers b = at_temperature(b40, T);
    for (double s : P.stresses_mpa) {
      const std::string name = P.temperatures_c.size() > 1 ? "T" + std::to_string(int(T)) + "_s" + std::to_string(int(std::lround(s * 100)))
                                                            : "s" + std::to_string(int(std::lround(s * 100)));
      std::vector<double> clean(tm.size());
      for (size_t i = 0; i < tm.size(); ++i) clean[i] = linear_strain(b, s, tm[i], P.t_load);
      switch (effect) {
        case Effect::none: break;
        case Effect::scaling:
          for (auto& e : clean) e *= f_scale;
          break;
        case Effect::spectrum: {
          const double tau_x = std::clamp(b.tau2 * std::pow(10.0, x_decades), 3 * dt, 2 * P.t_load);
          for (size_t i = 0; i < tm.size(); ++i) clean[i] = linear_strain(b, s, tm[i], P.t_load, {{b.E2 / x_q, tau_x}});
          break;
        }
        case Effect::nonlinearity: {
          auto rate_factor = [&](double x) {
            x = std::max(std::abs(x), 1e-12);
            if (law == 0) return std::sinh(x / s0) / (x / s0);
            if (law == 1) return 1 + std::pow(x / sc, n_cross - 1);
            return std::pow(x / s_mid, n_power - 1);
          };
          const double ref = rate_factor(s_mid);
          clean = nonlinear_strain(b, s, tm, P.t_load, [&](double x) { return rate_factor(x) / ref; });
          break;
        }
        case Effect::tertiary: {
          const double t_r = tr_hi * P.t_load * std::pow(s_hi / s, chi);
          clean = damage_strain(b, s, tm, P.t_load, t_r, phi);
          break;
        }
        case Effect::viscoplastic: {
          const double A = vp_f * linear_strain(b, s_mid, P.t_load - 1e-9, P.t_load);
          for (size_t i = 0; i < tm.size(); ++i) {
            const double on = std::min(tm[i], P.t_load) / P.t_load;
            clean[i] += A * std::pow(s / s_mid, vp_m) * (vp_b + (1 - vp_b) * std::pow(on, vp_p));
          }
          break;
        }
      }
      Curve m, sim;
      m.name = sim.name = name;
      for (size_t i = 0; i < tm.size(); ++i) {
        const double base = linear_strain(b, s, tm[i], P.t_load);
        const double sd = std::sqrt(abs * abs + rel * rel * clean[i] * clean[i]);
        signal2 += std::pow(clean[i] - base, 2), noise2 += sd * sd;
        m.time_s.push_back(tm[i]), m.stress_mpa.push_back(tm[i] < P.t_load ? s : 0.0);
        m.temperature_c.push_back(T), m.strain.push_back(clean[i] + sd * N(rng));
      }
      for (double t : ts) {
        const double base = linear_strain(b, s, t, P.t_load);
        sim.time_s.push_back(t), sim.stress_mpa.push_back(t < P.t_load ? s : 0.0);
        sim.temperature_c.push_back(T), sim.strain.push_back(base * (1 + sim_scatter * N(rng)));
      }
      d.measured.push_back(std::move(m)), d.simulated.push_back(std::move(sim));
    }
  }
  d.signal_to_noise = std::sqrt(signal2 / noise2);
  d.noise_rel = rel, d.noise_abs = abs;
  d.magnitude = effect == Effect::scaling ? f_scale : 0.0;
  return d;
}

}  // namespace creepdem::test
