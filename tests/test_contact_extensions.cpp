// Contact laws that extend the Burger's contact with the physics a DEM creep model is known to miss
// (creepdem diagnose's causes): `burgers_powerlaw` (stress-dependent viscosity), `burgers_damage`
// (tertiary creep and rupture), `burgers_viscoplastic` (irrecoverable flow), `burgers_prony` (several
// Kelvin bodies: a retardation spectrum). Each is driven through its C
// table with prescribed motion or force (contact_harness.hpp) and checked against `burgers` where it must
// reduce to it, and against the closed forms of its own physics.
#define BOOST_TEST_MODULE contact_extensions
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/macro_micro.hpp>

#include <cstdio>
#include <initializer_list>
#include <utility>
#include <vector>

#include "../plugins/contact_burgers/burgers_element.hpp"
#include "../plugins/contact_burgers_powerlaw/powerlaw_step.hpp"
#include "../plugins/contact_burgers_prony/prony_element.hpp"
#include "contact_harness.hpp"

using namespace creepdem;
using creepdem::burgers::Element;
using creepdem::test::rel_err;

namespace {

// Mortar-mortar micro parameters at 40 C, nu = 0.5, L = 1 mm (Eq. 1 of Ye et al. 2020).
BurgersMicro micro40() { return mortar_mortar_micro(table2(40), kPaperMortarPoisson, kPaperBeamLength); }
Element normal_of(const BurgersMicro& c) { return {c.k_mn, c.c_mn, c.k_kn, c.c_kn}; }
Element shear_of(const BurgersMicro& c) { return {c.k_ms, c.c_ms, c.k_ks, c.c_ks}; }
double retardation_time() { return micro40().c_kn / micro40().k_kn; }  // ~648 s, normal and shear alike

ParamMap with(ParamMap pm, std::initializer_list<std::pair<const char*, double>> extra) {
  for (const auto& [k, v] : extra) pm[k].number = v;
  return pm;
}

// burgers' parameters at 40 C, bonds that never slip (pure viscoelastic shear), plus `extra`.
ParamMap params40(std::initializer_list<std::pair<const char*, double>> extra = {}) {
  return with(with(burgers_params(micro40()), {{"bonded_friction", 0}}), extra);
}

struct ForceStep {
  creepdem_contact_output out{};
  bool converged = false;
};

// Advances `drv` by dt so that the end-of-step forces are (fn, fs along x), for laws whose forces are not
// affine in the end-of-step displacement (the harness's step_force assumes they are): Newton on copies
// of the driver, with a secant slope started at the instantaneous stiffness (kn, ks). Stops at a trial
// that breaks the contact (status 1).
ForceStep step_force_solved(test::ContactDriver& drv, double dt, double fn, double fs, double kn, double ks) {
  auto trial = [&](double on, double ds) {
    test::ContactDriver copy = drv;
    return copy.step_motion(dt, on, ds);
  };
  // Relative to the target, with a floor at the round-off of a force computed from the displacements.
  const double tol = 1e-12 * (std::abs(fn) + std::abs(fs)) +
                     1e-14 * (kn * std::abs(drv.overlap) + ks * std::abs(drv.shear)) + 1e-300;
  double on = drv.overlap, ds = 0;
  creepdem_contact_output o = trial(on, ds);
  double rn = o.normal_force - fn, rs = o.shear_force[0] - fs;
  ForceStep r;
  for (int it = 0; it < 40 && o.status == 0; ++it) {
    if (std::abs(rn) <= tol && std::abs(rs) <= tol) {
      r.converged = true;
      break;
    }
    const double on2 = on - rn / kn, ds2 = ds - rs / ks;
    o = trial(on2, ds2);
    const double rn2 = o.normal_force - fn, rs2 = o.shear_force[0] - fs;
    if (on2 != on && rn2 != rn) kn = (rn2 - rn) / (on2 - on);
    if (ds2 != ds && rs2 != rs) ks = (rs2 - rs) / (ds2 - ds);
    on = on2, ds = ds2, rn = rn2, rs = rs2;
  }
  r.out = drv.step_motion(dt, on, ds);
  return r;
}

// One fixed sequence of prescribed motion (load, creep-relaxation with shear and Coulomb slip, reversal,
// tension or separation, free recovery, reloading) at small and large steps. Returns every output force
// and the burgers history slots (the first 13 doubles of each extension's history) after every step.
std::vector<double> motion_trace(const LoadedPlugin& plugin, const ParamMap& pm, bool bonded) {
  const double tau = retardation_time();
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), bonded, bonded ? 2e-7 : 0.0);
  std::vector<double> v;
  auto record = [&](const creepdem_contact_output& o) {
    v.push_back(o.normal_force), v.push_back(o.shear_force[0]);
    for (int i = 0; i < 13; ++i) v.push_back(drv.history[size_t(i)]);
  };
  record(drv.step_motion(1e-6, drv.overlap + 1e-6, 0));
  for (int i = 0; i < 10; ++i) record(drv.step_motion(0.1 * tau, drv.overlap, 5e-8));
  for (int i = 0; i < 10; ++i) record(drv.step_motion(1e-3, drv.overlap, -1e-8));
  record(drv.step_motion(1e-6, bonded ? drv.overlap - 2e-6 : 1e-9, 0));
  for (int i = 0; i < 10; ++i) record(drv.step_motion(0.2 * tau, drv.overlap, 0));
  record(drv.step_motion(1e-6, drv.overlap + 1.5e-6, 2e-8));
  for (int i = 0; i < 20; ++i) record(drv.step_motion(0.05 * tau, drv.overlap, 1e-9));
  return v;
}

// Largest relative difference between two traces (0 when they are identical).
double trace_difference(const std::vector<double>& a, const std::vector<double>& b) {
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  double worst = 0;
  for (size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) worst = std::max(worst, std::abs(a[i] - b[i]) / std::max(std::abs(a[i]), 1e-300));
  return worst;
}

// The extension with `extra` against `burgers` on the same motion, bonded and unbonded.
double difference_from_burgers(const char* name, std::initializer_list<std::pair<const char*, double>> extra) {
  const auto burgers = test::load_contact_plugin("burgers");
  const auto ext = test::load_contact_plugin(name);
  const ParamMap base = burgers_params(micro40());
  double worst = 0;
  for (bool bonded : {false, true})
    worst = std::max(worst, trace_difference(motion_trace(burgers, base, bonded),
                                             motion_trace(ext, with(base, extra), bonded)));
  return worst;
}

}  // namespace

// ---------------------------------------------------------------------------------------------------
BOOST_AUTO_TEST_SUITE(powerlaw)

namespace pl = creepdem::burgers_powerlaw;

// Norton dashpot flow rate f (|f|/F_ref)^(n-1)/c.
double norton(double f, double c, double f_ref, double n) { return f * std::pow(std::abs(f) / f_ref, n - 1) / c; }

// Reference for one step of the nonlinear body: classical RK4 on the increments with many substeps.
void reference_step(const pl::Body& b, double h, double u0, double u1, double& uk, double& ud) {
  const Element& e = b.linear;
  const double k0 = uk, d0 = ud;
  auto rhs = [&](double t, double k, double d, double& dk, double& dd) {
    const double f = e.k_m * ((u0 - k0 - d0) + (u1 - u0) * t / h - k - d);
    dk = norton(f - e.k_k * (k0 + k), e.c_k, b.f_ref, b.n_k), dd = norton(f, e.c_m, b.f_ref, b.n_m);
  };
  const int n = 40000;
  const double s = h / n;
  double k = 0, d = 0;
  for (int i = 0; i < n; ++i) {
    const double t = i * s;
    double k1, d1, k2, d2, k3, d3, k4, d4;
    rhs(t, k, d, k1, d1);
    rhs(t + s / 2, k + s / 2 * k1, d + s / 2 * d1, k2, d2);
    rhs(t + s / 2, k + s / 2 * k2, d + s / 2 * d2, k3, d3);
    rhs(t + s, k + s * k3, d + s * d3, k4, d4);
    k += s / 6 * (k1 + 2 * k2 + 2 * k3 + k4), d += s / 6 * (d1 + 2 * d2 + 2 * d3 + d4);
  }
  uk = k0 + k, ud = d0 + d;
}

BOOST_AUTO_TEST_CASE(one_step_matches_reference_integration_at_large_steps) {
  // n_m = 3, n_k = 2, forces around F_ref: the viscosities change by factors of several within a step.
  const pl::Body b{normal_of(micro40()), 1.0, 3.0, 2.0};
  const double tau = retardation_time(), scale = 1.0 / b.linear.k_m;  // displacements of ~1 N
  double worst = 0;
  // A ramp of 1.5 N worth of displacement (the forces change by ~100% within the step), and DEM-like
  // steps whose ramp is 1e-6 of the displacement.
  struct Case {
    double h, du;
  };
  for (const Case& k : {Case{1e-7, 1.5}, Case{1e-3 * tau, 1.5}, Case{0.2 * tau, 1.5}, Case{1.0 * tau, 1.5},
                        Case{5.0 * tau, 1.5}, Case{1e-7, 1e-6}, Case{1e-3 * tau, 1e-6}}) {
    const double h = k.h;
    pl::State<1> s{{0.3 * scale}, {0.5 * scale}};
    double kr = s.uk[0], dr = s.ud[0];
    const double u0 = 1.0 * scale, u1 = (1.0 + k.du) * scale;
    int substeps = 0;
    pl::step<1>(b, h, &u0, &u1, s, &substeps);
    reference_step(b, h, u0, u1, kr, dr);
    const double err = std::hypot(s.uk[0] - kr, s.ud[0] - dr) / std::hypot(kr - 0.3 * scale, dr - 0.5 * scale);
    BOOST_TEST_INFO("h = " << h << " s, " << substeps << " substeps");
    BOOST_TEST(err < 2e-4);
    worst = std::max(worst, err);
    std::printf("powerlaw step h = %.3g tau, ramp %g: %d substeps, rel err of the increment vs RK4 %.2e\n",
                h / tau, k.du, substeps, err);
  }
  std::printf("powerlaw: worst one-step relative error %.2e\n", worst);
}

BOOST_AUTO_TEST_CASE(exponents_of_one_reproduce_burgers) {
  const double diff = difference_from_burgers("burgers_powerlaw", {{"F_ref", 3.0}, {"n_m", 1.0}, {"n_k", 1.0}});
  std::printf("powerlaw n = 1 vs burgers: max relative difference %.2e\n", diff);
  BOOST_TEST(diff <= 1e-15);
}

// Constant force F from t = 0 on a Kelvin-less contact (Kelvin dashpot locked): x = F/k_m + t (F/F_ref)^(n-1) F/c_m.
BOOST_AUTO_TEST_CASE(maxwell_creep_matches_norton_closed_form) {
  const auto plugin = test::load_contact_plugin("burgers_powerlaw");
  const BurgersMicro c = micro40();
  const double f_ref = 1.0, n = 2.5, tau = retardation_time();
  double worst = 0;
  for (double F : {0.5, 2.0}) {
    const ParamMap pm = params40({{"c_kn", HUGE_VAL}, {"c_ks", HUGE_VAL}, {"F_ref", f_ref}, {"n_m", n}, {"n_k", 2.0}});
    test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
    const double Fs = 0.3 * F;
    step_force_solved(drv, 1e-9 * tau, F, Fs, c.k_mn, c.k_ms);
    const double t0 = drv.time;
    double err = 0;
    while (drv.time < 20 * tau) {
      BOOST_REQUIRE(step_force_solved(drv, 0.2 * tau, F, Fs, c.k_mn, c.k_ms).converged);
      const double t = drv.time - t0;
      err = std::max(err, rel_err(drv.overlap, F / c.k_mn + t * norton(F, c.c_mn, f_ref, n)));
      err = std::max(err, rel_err(drv.shear, Fs / c.k_ms + t * norton(Fs, c.c_ms, f_ref, n)));
    }
    BOOST_TEST_INFO("F = " << F << " N");
    BOOST_TEST(err < 5e-3);
    worst = std::max(worst, err);
  }
  std::printf("powerlaw Maxwell creep vs closed form: max rel err %.2e (dt = 0.2 tau)\n", worst);
}

// Late-time creep rate under two constant forces: the Maxwell dashpot's Norton law, rate ratio (F2/F1)^n_m.
BOOST_AUTO_TEST_CASE(steady_creep_rate_scales_as_force_to_the_n) {
  const auto plugin = test::load_contact_plugin("burgers_powerlaw");
  const BurgersMicro c = micro40();
  const double n_m = 3.0, tau = retardation_time(), dt = 0.25 * tau;
  const ParamMap pm = params40({{"F_ref", 1.0}, {"n_m", n_m}, {"n_k", 1.5}});
  auto late_rate = [&](double F) {
    test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
    step_force_solved(drv, 1e-9 * tau, F, 0, c.k_mn, c.k_ms);
    double x_before = 0, t_before = 0;
    while (drv.time < 100 * tau) {
      if (drv.time < 90 * tau) x_before = drv.overlap, t_before = drv.time;
      BOOST_REQUIRE(step_force_solved(drv, dt, F, 0, c.k_mn, c.k_ms).converged);
    }
    return (drv.overlap - x_before) / (drv.time - t_before);
  };
  const double F1 = 0.5, F2 = 1.5;
  const double r1 = late_rate(F1), r2 = late_rate(F2);
  const double err = rel_err(r2 / r1, std::pow(F2 / F1, n_m));
  std::printf("powerlaw steady rate ratio %.6g vs (F2/F1)^n %.6g: rel err %.2e; rate at F1 vs Norton %.2e\n",
              r2 / r1, std::pow(F2 / F1, n_m), err, rel_err(r1, norton(F1, c.c_mn, 1.0, n_m)));
  BOOST_TEST(err < 5e-3);
  BOOST_TEST(rel_err(r1, norton(F1, c.c_mn, 1.0, n_m)) < 5e-3);
}

// Creep and recovery of the whole body, normal and shear, against the closed form: the Maxwell dashpot
// creeps at the Norton rate; the Kelvin dashpot force y = F - k_k u_k relaxes as
// y = y0 (1 + q a t (|y0|/F_ref)^q)^(-1/q), q = n_k - 1, a = k_k/c_k (also after unloading, with y0 = -k_k u_k).
BOOST_AUTO_TEST_CASE(creep_and_recovery_match_closed_form) {
  const auto plugin = test::load_contact_plugin("burgers_powerlaw");
  const BurgersMicro c = micro40();
  const double f_ref = 1.0, n_m = 2.0, n_k = 3.0, tau = retardation_time(), q = n_k - 1;
  const ParamMap pm = params40({{"F_ref", f_ref}, {"n_m", n_m}, {"n_k", n_k}});
  auto kelvin = [&](const Element& e, double y0, double t) {
    return y0 * std::pow(1 + q * e.k_k / e.c_k * t * std::pow(std::abs(y0) / f_ref, q), -1 / q);
  };
  auto creep = [&](const Element& e, double F, double t) {
    return F / e.k_m + t * norton(F, e.c_m, f_ref, n_m) + (F - kelvin(e, F, t)) / e.k_k;
  };
  auto recovery = [&](const Element& e, double F, double t1, double t) {
    const double uk1 = (F - kelvin(e, F, t1)) / e.k_k;
    return t1 * norton(F, e.c_m, f_ref, n_m) - kelvin(e, -e.k_k * uk1, t - t1) / e.k_k;
  };
  const Element en = normal_of(c), es = shear_of(c);
  // Under F = 1.5 F_ref the Kelvin dashpot's tangent viscosity is c_k / (n_k (F/F_ref)^2): the loaded
  // retardation time is tau / 6.75, so 0.03 tau is 0.2 of it. At 0.2 tau (1.35 loaded retardation times)
  // the error is the harness's (displacement linear in time within a step, so the force is F only at
  // the step's ends), not the law's (one_step_matches_reference_integration_at_large_steps).
  struct Case {
    double frac, tolerance;
  };
  for (const Case& k : {Case{0.005, 5e-3}, Case{0.03, 5e-3}, Case{0.2, 3e-2}}) {
    const double frac = k.frac;
    test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
    const double F = 1.5, Fs = 0.5, dt = frac * tau, t1 = 3 * tau;
    step_force_solved(drv, 1e-9 * tau, F, Fs, c.k_mn, c.k_ms);
    const double t0 = drv.time;
    double creep_err = 0, rec_err = 0;
    while (drv.time - t0 < t1 - 1e-6 * tau) {
      BOOST_REQUIRE(step_force_solved(drv, dt, F, Fs, c.k_mn, c.k_ms).converged);
      const double t = drv.time - t0;
      creep_err = std::max({creep_err, rel_err(drv.overlap, creep(en, F, t)), rel_err(drv.shear, creep(es, Fs, t))});
    }
    const double t_unload = drv.time - t0;
    step_force_solved(drv, 1e-9 * tau, 0, 0, c.k_mn, c.k_ms);
    while (drv.time - t0 < 8 * tau) {
      BOOST_REQUIRE(step_force_solved(drv, dt, 0, 0, c.k_mn, c.k_ms).converged);
      const double t = drv.time - t0;
      rec_err = std::max({rec_err, rel_err(drv.overlap, recovery(en, F, t_unload, t)),
                          rel_err(drv.shear, recovery(es, Fs, t_unload, t))});
    }
    BOOST_TEST_INFO("dt = " << frac << " tau");
    BOOST_TEST(creep_err < k.tolerance);
    BOOST_TEST(rec_err < k.tolerance);
    std::printf("powerlaw creep/recovery dt = %.3f tau: max rel err creep %.2e recovery %.2e\n", frac, creep_err,
                rec_err);
  }
}

BOOST_AUTO_TEST_CASE(exponents_below_one_are_refused) {
  const auto plugin = test::load_contact_plugin("burgers_powerlaw");
  BOOST_CHECK_THROW(test::resolve(plugin, params40({{"n_m", 0.5}})), Error);
  BOOST_TEST(test::resolve(plugin, params40()).size() == 13u);
}

BOOST_AUTO_TEST_SUITE_END()

// ---------------------------------------------------------------------------------------------------
BOOST_AUTO_TEST_SUITE(damage)

constexpr int kDamageSlot = 13;  // `damage` in the history

BOOST_AUTO_TEST_CASE(zero_damage_rate_reproduces_burgers) {
  const double diff = difference_from_burgers("burgers_damage", {{"damage_rate", 0.0}, {"F_ref", 0.5}, {"r", 3}});
  std::printf("damage A = 0 vs burgers: max relative difference %.2e\n", diff);
  BOOST_TEST(diff <= 1e-15);
}

// Maxwell-only contact (Kelvin dashpot locked) under a constant force F: D(t) = 1 - (1 - t/t_r)^(1/(r+1)),
// t_r = 1/(A (r+1) (F/F_ref)^r); rupture at t_c = t_r (1 - (1 - D_crit)^(r+1)); displacement
// x = F/(k_m (1-D)) + (F/c_m) t_r (r+1)/r (1 - (1 - t/t_r)^(r/(r+1))) (the dashpot flows at F/(c_m (1-D))).
BOOST_AUTO_TEST_CASE(maxwell_rupture_time_matches_kachanov) {
  const auto plugin = test::load_contact_plugin("burgers_damage");
  const BurgersMicro c = micro40();
  const double F = 1.0, f_ref = 0.8, r = 2.0, A = 2e-5;
  const double t_r = 1 / (A * (r + 1) * std::pow(F / f_ref, r));
  for (double d_crit : {0.5, 0.999}) {
    const ParamMap pm = params40({{"c_kn", HUGE_VAL}, {"c_ks", HUGE_VAL}, {"damage_rate", A}, {"F_ref", f_ref},
                                  {"r", r}, {"D_crit", d_crit}});
    test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
    const double dt = t_r / 1987;  // not a divisor of t_c: the rupture step ends up to dt after it
    step_force_solved(drv, 1e-9 * t_r, F, 0, c.k_mn, c.k_ms);
    double d_err = 0, x_err = 0, t_break = -1;
    for (int i = 0; i < 4000 && t_break < 0; ++i) {
      const ForceStep s = step_force_solved(drv, dt, F, 0, c.k_mn, c.k_ms);
      const double t = drv.time;
      if (s.out.status == 1 || !s.converged) {  // broke, or can no longer carry F: rupture in this step
        t_break = t;
        std::printf("damage D_crit = %.3f: %s at D = %.4f\n", d_crit,
                    s.out.status == 1 ? "status 1" : "force no longer carried", drv.history[kDamageSlot]);
        break;
      }
      const double D = 1 - std::pow(1 - t / t_r, 1 / (r + 1));
      if (t < 0.99 * t_r) {  // D < 0.78: beyond, a step of t_r/1987 takes D a large part of the way
        d_err = std::max(d_err, std::abs(drv.history[kDamageSlot] - D));
        const double flow = F / c.c_mn * t_r * (r + 1) / r * (1 - std::pow(1 - t / t_r, r / (r + 1)));
        const double x = F / (c.k_mn * (1 - D)) + flow;
        x_err = std::max(x_err, rel_err(drv.overlap, x));
      }
    }
    const double t_c = t_r * (1 - std::pow(1 - d_crit, r + 1));
    const double err = rel_err(t_break, t_c);
    BOOST_TEST_INFO("D_crit = " << d_crit);
    BOOST_TEST(err < 1e-2);
    BOOST_TEST(d_err < 1e-3);
    BOOST_TEST(x_err < 5e-3);
    std::printf("damage D_crit = %.3f: rupture at %.6g s vs closed form %.6g s (rel err %.2e; t_r = %.6g s); "
                "max |D - D_exact| %.2e, displacement rel err %.2e (dt = t_r/1987)\n",
                d_crit, t_break, t_c, err, t_r, d_err, x_err);
  }
}

// With the Kelvin body: primary creep (rate falls), then damage makes it rise again (tertiary).
BOOST_AUTO_TEST_CASE(creep_rate_has_a_minimum_then_accelerates) {
  const auto plugin = test::load_contact_plugin("burgers_damage");
  const BurgersMicro c = micro40();
  const double tau = retardation_time(), F = 1.0, r = 2.0;
  const double t_r = 12 * tau, A = 1 / (t_r * (r + 1));  // F_ref = F
  const ParamMap pm = params40({{"damage_rate", A}, {"F_ref", F}, {"r", r}, {"D_crit", 0.95}});
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
  step_force_solved(drv, 1e-9 * tau, F, 0, c.k_mn, c.k_ms);
  std::vector<double> rate, time;
  const double dt = 0.05 * tau;
  while (true) {
    const double x0 = drv.overlap;
    const ForceStep s = step_force_solved(drv, dt, F, 0, c.k_mn, c.k_ms);
    if (s.out.status == 1 || !s.converged) break;
    rate.push_back((drv.overlap - x0) / dt), time.push_back(drv.time);
  }
  BOOST_REQUIRE(rate.size() > 20u);
  const size_t k = size_t(std::min_element(rate.begin(), rate.end()) - rate.begin());
  std::printf("damage: creep rate %.3e at start, minimum %.3e at t = %.2f tau, %.3e at the end (t = %.2f tau,"
              " rupture closed form %.2f tau)\n", rate.front(), rate[k], time[k] / tau, rate.back(),
              time.back() / tau, t_r * (1 - std::pow(0.05, r + 1)) / tau);
  BOOST_TEST(k > 2u);
  BOOST_TEST(k + 3 < rate.size());
  BOOST_TEST(rate.front() > 2 * rate[k]);
  BOOST_TEST(rate.back() > 2 * rate[k]);
  BOOST_TEST(rel_err(time.back(), t_r * (1 - std::pow(0.05, r + 1))) < 1e-2);
}

BOOST_AUTO_TEST_CASE(breaking_ends_the_contact_with_zero_force) {
  const auto plugin = test::load_contact_plugin("burgers_damage");
  const double A = 1e-3;
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, params40({{"damage_rate", A}, {"D_crit", 0.3}})),
                          true, 0.0);
  creepdem_contact_output out{};
  int steps = 0;
  // Held at 1 um (F_e = 2.2 N, relaxing slowly): dD/dt ~ A (F_e/F_ref)^2 ~ 5e-3/s reaches D_crit in ~60 s.
  for (; steps < 10000 && out.status == 0; ++steps) out = drv.step_motion(1.0, 1e-6, 0);
  BOOST_TEST(out.status == 1);
  BOOST_TEST(out.normal_force == 0.0);
  BOOST_TEST(drv.history[kDamageSlot] >= 0.3);
}

BOOST_AUTO_TEST_SUITE_END()

// ---------------------------------------------------------------------------------------------------
BOOST_AUTO_TEST_SUITE(viscoplastic)

BOOST_AUTO_TEST_CASE(an_infinite_or_unreached_slider_reproduces_burgers) {
  const double inf_fy = difference_from_burgers("burgers_viscoplastic", {{"F_y", HUGE_VAL}, {"c_p", 1e9}});
  const double inf_cp = difference_from_burgers("burgers_viscoplastic", {{"F_y", 0.1}, {"c_p", HUGE_VAL}});
  // A finite slider the load never reaches takes the locked path: the same arithmetic.
  const double unreached = difference_from_burgers(
      "burgers_viscoplastic", {{"F_y", 1e3}, {"c_p", 1e9}, {"F_ys", 1e3}, {"c_ps", 1e9}});
  std::printf("viscoplastic vs burgers: F_y = inf %.2e, c_p = inf %.2e, F_y unreached %.2e\n", inf_fy, inf_cp,
              unreached);
  BOOST_TEST(inf_fy <= 1e-15);
  BOOST_TEST(inf_cp <= 1e-15);
  BOOST_TEST(unreached <= 1e-15);
}

struct CreepRecovery {
  double creep = 0, recovery = 0, residual_normal = 0, residual_shear = 0, rate_normal = 0, rate_shear = 0;
};

// Constant forces (F, Fs) above yield from t = 0 to t1, then zero: the burgers closed form plus the
// slider's flow (F - F_y) t/c_p (it flows from the load on and keeps it after unloading).
CreepRecovery slider_creep_recovery(double dt_over_tau) {
  const auto plugin = test::load_contact_plugin("burgers_viscoplastic");
  const BurgersMicro c = micro40();
  const Element en = normal_of(c), es = shear_of(c);
  const double tau = retardation_time(), dt = dt_over_tau * tau, t1 = 2 * tau;
  const double F = 1.0, Fy = 0.4, cp = 0.5 * c.c_mn, Fs = 0.3, Fys = 0.1, cps = c.c_ms;
  const ParamMap pm = params40({{"F_y", Fy}, {"c_p", cp}, {"F_ys", Fys}, {"c_ps", cps}});
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
  CreepRecovery e;
  auto flow = [](double f, double fy, double c_p, double t) { return (f - fy) * t / c_p; };
  step_force_solved(drv, 1e-9 * tau, F, Fs, c.k_mn, c.k_ms);
  const double t0 = drv.time;
  double x_mid = 0, s_mid = 0, t_mid = 0;
  while (drv.time - t0 < t1 - 1e-6 * tau) {
    BOOST_REQUIRE(step_force_solved(drv, dt, F, Fs, c.k_mn, c.k_ms).converged);
    const double t = drv.time - t0;
    if (t <= 0.5 * t1) x_mid = drv.overlap, s_mid = drv.shear, t_mid = t;
    e.creep = std::max({e.creep, rel_err(drv.overlap, F * burgers::creep_compliance(en, t) + flow(F, Fy, cp, t)),
                        rel_err(drv.shear, Fs * burgers::creep_compliance(es, t) + flow(Fs, Fys, cps, t))});
  }
  // Rate over the second half less the Burger's rate: the slider's (F - F_y)/c_p.
  const double t_end = drv.time - t0;
  auto burgers_rate = [&](const Element& el, double f) {
    return f * (burgers::creep_compliance(el, t_end) - burgers::creep_compliance(el, t_mid)) / (t_end - t_mid);
  };
  e.rate_normal = rel_err((drv.overlap - x_mid) / (t_end - t_mid) - burgers_rate(en, F), (F - Fy) / cp);
  e.rate_shear = rel_err((drv.shear - s_mid) / (t_end - t_mid) - burgers_rate(es, Fs), (Fs - Fys) / cps);
  step_force_solved(drv, 1e-9 * tau, 0, 0, c.k_mn, c.k_ms);
  while (drv.time - t0 < 20 * tau) {
    BOOST_REQUIRE(step_force_solved(drv, dt, 0, 0, c.k_mn, c.k_ms).converged);
    const double t = drv.time - t0;
    const double xn = F * (burgers::creep_compliance(en, t) - burgers::creep_compliance(en, t - t_end));
    const double xs = Fs * (burgers::creep_compliance(es, t) - burgers::creep_compliance(es, t - t_end));
    e.recovery = std::max({e.recovery, rel_err(drv.overlap, xn + flow(F, Fy, cp, t_end)),
                           rel_err(drv.shear, xs + flow(Fs, Fys, cps, t_end))});
  }
  // 18 tau after unloading the Kelvin bodies have recovered (e^-18): what is left is permanent, the
  // Maxwell dashpot's F t1/c_m plus the slider's.
  e.residual_normal = rel_err(drv.overlap, F * t_end / c.c_mn + flow(F, Fy, cp, t_end));
  e.residual_shear = rel_err(drv.shear, Fs * t_end / c.c_ms + flow(Fs, Fys, cps, t_end));
  return e;
}

BOOST_AUTO_TEST_CASE(creep_above_yield_and_residual_after_unloading_match_closed_form) {
  for (double frac : {0.005, 0.2}) {
    const CreepRecovery e = slider_creep_recovery(frac);
    BOOST_TEST_INFO("dt = " << frac << " tau");
    BOOST_TEST(e.creep < 5e-3);
    BOOST_TEST(e.recovery < 5e-3);
    BOOST_TEST(e.rate_normal < 5e-3);
    BOOST_TEST(e.rate_shear < 5e-3);
    BOOST_TEST(e.residual_normal < 5e-3);
    BOOST_TEST(e.residual_shear < 5e-3);
    std::printf("viscoplastic dt = %.3f tau: max rel err creep %.2e recovery %.2e; extra rate normal %.2e shear "
                "%.2e; residual normal %.2e shear %.2e\n",
                frac, e.creep, e.recovery, e.rate_normal, e.rate_shear, e.residual_normal, e.residual_shear);
  }
}

// A displacement ramp that takes the force through F_y inside one large step: the switching time is
// resolved, so one step and 20000 steps end in the same state.
BOOST_AUTO_TEST_CASE(yield_crossing_inside_a_step_is_resolved) {
  const auto plugin = test::load_contact_plugin("burgers_viscoplastic");
  const BurgersMicro c = micro40();
  const double tau = retardation_time(), rate = 2e-9;  // m/s: the force rises through F_y = 0.5 N
  const ParamMap pm = params40({{"F_y", 0.5}, {"c_p", 0.2 * c.c_mn}});
  auto end_state = [&](int steps) {
    test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
    const double h = 2 * tau / steps;
    creepdem_contact_output out{};
    for (int i = 0; i < steps; ++i) out = drv.step_motion(h, rate * (i + 1) * h, 0);
    return std::make_pair(out.normal_force, drv.history[13]);  // force, slider displacement
  };
  const auto [f1, p1] = end_state(1);
  const auto [f2, p2] = end_state(20000);
  std::printf("viscoplastic crossing: 1 step F = %.9g N u_p = %.9g m; 20000 steps F = %.9g N u_p = %.9g m\n", f1,
              p1, f2, p2);
  BOOST_TEST(p1 > 0);
  BOOST_TEST(f1 > 0.5);
  BOOST_TEST(rel_err(f1, f2) < 1e-8);
  BOOST_TEST(rel_err(p1, p2) < 1e-8);
}

BOOST_AUTO_TEST_SUITE_END()

// ---------------------------------------------------------------------------------------------------
BOOST_AUTO_TEST_SUITE(prony)

namespace pr = creepdem::prony;

// Four Kelvin bodies with retardation times over 4.5 decades and a Maxwell time of 5000 s.
pr::Body spectrum() {
  pr::Body b;
  b.k_m = 2e6, b.c_m = 1e10, b.kelvin = 4;
  const double k[4] = {1e6, 2e6, 5e5, 3e6}, tau[4] = {1, 30, 1000, 3e4};
  for (int i = 0; i < 4; ++i) b.k[i] = k[i], b.c[i] = k[i] * tau[i];
  return b;
}

// RK4 on the increments of the 5-state body, with substeps well below the fastest time constant.
void reference_step(const pr::Body& b, double h, double u0, double u1, pr::State& s) {
  const pr::State x0 = s;
  auto rhs = [&](double t, const double* dx, double* out) {
    double sum = 0;
    for (int i = 0; i < 5; ++i) sum += x0.x[i];
    for (int i = 0; i < 5; ++i) sum += dx[i];
    const double f = b.k_m * ((u0 - 0) + (u1 - u0) * t / h - sum);
    for (int i = 0; i < 4; ++i) out[i] = (f - b.k[i] * (x0.x[i] + dx[i])) / b.c[i];
    out[4] = f / b.c_m;
  };
  double fastest = b.k_m / b.c_m;
  for (int i = 0; i < 4; ++i) fastest += (b.k_m + b.k[i]) / b.c[i];
  const int n = std::max(4000, int(std::ceil(10 * fastest * h)));
  const double st = h / n;
  double dx[5] = {}, k1[5], k2[5], k3[5], k4[5], tmp[5];
  for (int j = 0; j < n; ++j) {
    const double t = j * st;
    rhs(t, dx, k1);
    for (int i = 0; i < 5; ++i) tmp[i] = dx[i] + st / 2 * k1[i];
    rhs(t + st / 2, tmp, k2);
    for (int i = 0; i < 5; ++i) tmp[i] = dx[i] + st / 2 * k2[i];
    rhs(t + st / 2, tmp, k3);
    for (int i = 0; i < 5; ++i) tmp[i] = dx[i] + st * k3[i];
    rhs(t + st, tmp, k4);
    for (int i = 0; i < 5; ++i) dx[i] += st / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  for (int i = 0; i < 5; ++i) s.x[i] = x0.x[i] + dx[i];
}

BOOST_AUTO_TEST_CASE(one_step_matches_reference_integration) {
  const pr::Body b = spectrum();
  const double scale = 1e-6;
  double worst = 0;
  for (double h : {1e-7, 1e-2, 1.0, 100.0, 1e4, 1e5}) {
    pr::State s, r;
    for (int i = 0; i < 5; ++i) s.x[i] = (0.1 + 0.07 * i) * scale;
    r = s;
    const double u0 = 1.5 * scale, u1 = 2.2 * scale;
    pr::advance(b, pr::make_step(b, h), u0, u1, s);
    reference_step(b, h, u0, u1, r);
    double diff = 0, inc = 0, size = 0;
    for (int i = 0; i < 5; ++i) {
      const double x0 = (0.1 + 0.07 * i) * scale;
      diff += std::pow(s.x[i] - r.x[i], 2), inc += std::pow(r.x[i] - x0, 2), size += r.x[i] * r.x[i];
    }
    const double err = std::sqrt(diff) / (std::sqrt(inc) + 1e-15 * std::sqrt(size));
    BOOST_TEST_INFO("h = " << h << " s");
    BOOST_TEST(err < 1e-9);
    worst = std::max(worst, err);
  }
  std::printf("prony: worst relative step error vs RK4 (retardation times 1 s .. 3e4 s) %.2e\n", worst);
}

BOOST_AUTO_TEST_CASE(only_the_first_kelvin_body_reproduces_burgers) {
  const double diff = difference_from_burgers("burgers_prony", {});
  std::printf("prony with one Kelvin body vs burgers: max relative difference %.2e\n", diff);
  BOOST_TEST(diff <= 1e-15);
}

// Two Kelvin bodies (2 k, 2 c) in series are one body (k, c): the general path against `burgers`.
BOOST_AUTO_TEST_CASE(a_kelvin_body_split_in_two_halves_is_the_same_body) {
  const auto burgers = test::load_contact_plugin("burgers");
  const auto prony = test::load_contact_plugin("burgers_prony");
  const BurgersMicro c = micro40();
  const ParamMap base = burgers_params(c);
  const ParamMap split = with(base, {{"k_kn", 2 * c.k_kn}, {"c_kn", 2 * c.c_kn}, {"k_kn2", 2 * c.k_kn},
                                     {"c_kn2", 2 * c.c_kn}, {"k_ks", 2 * c.k_ks}, {"c_ks", 2 * c.c_ks},
                                     {"k_ks2", 2 * c.k_ks}, {"c_ks2", 2 * c.c_ks}});
  double worst = 0;
  for (bool bonded : {false, true}) {
    const std::vector<double> a = motion_trace(burgers, base, bonded), b = motion_trace(prony, split, bonded);
    double scale = 0;  // the largest force of the trace
    for (size_t i = 0; i < a.size(); i += 15) scale = std::max({scale, std::abs(a[i]), std::abs(a[i + 1])});
    for (size_t i = 0; i < a.size(); i += 15)  // the two forces of each record (the histories differ)
      for (size_t j = i; j < i + 2; ++j) worst = std::max(worst, std::abs(a[j] - b[j]) / scale);
  }
  std::printf("prony, Kelvin body split in two, vs burgers: max force difference / largest force %.2e\n", worst);
  BOOST_TEST(worst < 1e-9);
}

// Creep at constant force and recovery after unloading, against the Prony compliance, with steps
// growing geometrically (2% of the time since the last load change) over five decades of time.
BOOST_AUTO_TEST_CASE(creep_and_recovery_match_the_prony_compliance) {
  const auto plugin = test::load_contact_plugin("burgers_prony");
  const BurgersMicro c = micro40();
  const pr::Body bn = [&] {
    pr::Body b;
    b.k_m = c.k_mn, b.c_m = c.c_mn, b.kelvin = 3;
    const double k[3] = {2 * c.k_kn, c.k_kn, 3 * c.k_kn}, tau[3] = {10, 300, 1e4};
    for (int i = 0; i < 3; ++i) b.k[i] = k[i], b.c[i] = k[i] * tau[i];
    return b;
  }();
  ParamMap pm = params40({{"k_kn", bn.k[0]}, {"c_kn", bn.c[0]}, {"k_kn2", bn.k[1]}, {"c_kn2", bn.c[1]},
                          {"k_kn3", bn.k[2]}, {"c_kn3", bn.c[2]}});
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 0.0);
  const double F = 1.0, t1 = 3e4;
  drv.step_force(1e-6, F, 0);
  const double t0 = drv.time;
  double creep = 0, recovery = 0;
  while (drv.time - t0 < t1) {
    drv.step_force(std::max(0.02 * (drv.time - t0), 1e-3), F, 0);
    creep = std::max(creep, rel_err(drv.overlap, F * pr::creep_compliance(bn, drv.time - t0)));
  }
  const double t_unload = drv.time - t0;
  drv.step_force(1e-6, 0, 0);
  const double t_u = drv.time;
  while (drv.time - t_u < 1e5) {
    drv.step_force(std::max(0.02 * (drv.time - t_u), 1e-3), 0, 0);
    const double t = drv.time - t0;
    recovery = std::max(recovery, rel_err(drv.overlap, F * (pr::creep_compliance(bn, t) -
                                                            pr::creep_compliance(bn, t - t_unload))));
  }
  std::printf("prony creep/recovery (retardation 10 s .. 1e4 s, dt = 2%% of t): max rel err creep %.2e "
              "recovery %.2e\n", creep, recovery);
  BOOST_TEST(creep < 5e-3);
  BOOST_TEST(recovery < 5e-3);
}

BOOST_AUTO_TEST_CASE(a_dashpot_without_a_spring_is_refused) {
  const auto plugin = test::load_contact_plugin("burgers_prony");
  BOOST_CHECK_THROW(test::resolve(plugin, params40({{"c_kn3", 1e9}})), Error);
  BOOST_TEST(test::resolve(plugin, params40({{"c_kn3", 1e9}, {"k_kn3", 1e6}})).size() == 22u);
}

BOOST_AUTO_TEST_SUITE_END()

// ---------------------------------------------------------------------------------------------------
BOOST_AUTO_TEST_SUITE(all_extensions)

// |F_s| after each step of a shear history along (cos a, sin a, 0) in the tangent plane of n = z (bonded
// contact loaded in compression, sheared into Coulomb slip and held), and the largest force component
// off that direction relative to |F_s|.
std::vector<double> shear_history(const LoadedPlugin& plugin, const ParamMap& pm, double angle, double& off_axis) {
  const std::vector<double> p = test::resolve(plugin, pm);
  const creepdem_contact_vtable& law = *plugin.info().contact;
  std::vector<double> h(size_t(plugin.history_size()), 0.0);
  creepdem_contact_input in{};
  in.normal[2] = 1, in.bonded = 1, in.radius_i = in.radius_j = 0.5e-3, in.mass_eff = 1;
  law.init_history(p.data(), &in, h.data());
  const double tau = retardation_time(), ca = std::cos(angle), sa = std::sin(angle);
  std::vector<double> magnitudes;
  off_axis = 0;
  for (int i = 0; i < 60; ++i) {
    const bool first = i == 0;
    in.dt = first ? 1e-6 : 0.05 * tau;
    in.overlap = 1e-6;
    const double v = first ? 0.0 : (i < 40 ? 2e-8 : 0.0) / in.dt;  // 20 nm a step, then held
    in.shear_velocity[0] = v * ca, in.shear_velocity[1] = v * sa, in.shear_velocity[2] = 0;
    creepdem_contact_output out{};
    law.compute(p.data(), &in, h.data(), &out);
    const double mag = std::hypot(out.shear_force[0], out.shear_force[1]);
    magnitudes.push_back(mag);
    if (mag > 0) off_axis = std::max(off_axis, std::abs(out.shear_force[1] * ca - out.shear_force[0] * sa) / mag);
  }
  return magnitudes;
}

// The shear laws act on the tangent vector as a whole (nonlinear ones through its magnitude), so the
// response to the same shear history does not depend on its direction in the tangent plane.
BOOST_AUTO_TEST_CASE(shear_laws_are_isotropic_in_the_tangent_plane) {
  const BurgersMicro c = micro40();
  struct Law {
    const char* name;
    ParamMap params;
  };
  const std::vector<Law> laws = {
      {"burgers_powerlaw", with(burgers_params(c), {{"F_ref", 0.3}, {"n_m", 3.0}, {"n_k", 2.0}})},
      {"burgers_damage", with(burgers_params(c), {{"damage_rate", 1e-4}, {"F_ref", 0.5}, {"r", 2.0}})},
      {"burgers_viscoplastic",
       with(burgers_params(c), {{"F_y", 0.5}, {"c_p", c.c_mn}, {"F_ys", 0.2}, {"c_ps", c.c_ms}})},
      {"burgers_prony", with(burgers_params(c), {{"k_ks2", c.k_ks}, {"c_ks2", 10 * c.c_ks}})},
  };
  for (const Law& law : laws) {
    const auto plugin = test::load_contact_plugin(law.name);
    double off0 = 0, off1 = 0;
    const std::vector<double> a = shear_history(plugin, law.params, 0.0, off0);
    const std::vector<double> b = shear_history(plugin, law.params, 0.7, off1);
    double diff = 0, largest = 0;
    for (size_t i = 0; i < a.size(); ++i)
      diff = std::max(diff, std::abs(a[i] - b[i])), largest = std::max(largest, a[i]);
    BOOST_TEST_INFO(law.name);
    BOOST_TEST(largest > 0.1);  // the history did load the contact in shear
    BOOST_TEST(diff / largest < 1e-10);
    BOOST_TEST(std::max(off0, off1) < 1e-10);
    std::printf("%s: shear along 0 and 0.7 rad, max |F_s| difference / max |F_s| %.2e, off-axis %.2e\n", law.name,
                diff / largest, std::max(off0, off1));
  }
}

BOOST_AUTO_TEST_SUITE_END()
