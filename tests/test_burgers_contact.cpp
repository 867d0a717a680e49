// The `burgers` contact law: the exact step of its element, creep and recovery under prescribed force
// against the closed form (directly through the plugin's C table, at a small and a large step), slip,
// separation, tension, and creep of two-particle Worlds with Table 2 (40 C) parameters.
#define BOOST_TEST_MODULE burgers_contact
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/macro_micro.hpp>

#include <cstdio>

#include "../plugins/contact_burgers/burgers_element.hpp"
#include "contact_harness.hpp"

namespace tt = boost::test_tools;
using creepdem::test::OneThread;
BOOST_TEST_GLOBAL_FIXTURE(OneThread);
using namespace creepdem;
using creepdem::burgers::Element;
using creepdem::test::rel_err;

namespace {

// Mortar-mortar micro parameters at 40 C, nu = 0.5, L = 1 mm (Eq. 1).
BurgersMicro micro40() { return mortar_mortar_micro(table2(40), kPaperMortarPoisson, kPaperBeamLength); }
Element normal_of(const BurgersMicro& c) { return {c.k_mn, c.c_mn, c.k_kn, c.c_kn}; }
Element shear_of(const BurgersMicro& c) { return {c.k_ms, c.c_ms, c.k_ks, c.c_ks}; }

// Reference for one step: classical RK4 on dx/dt = A x + b u(t), u linear over the step, many substeps.
// It integrates the increment x - x0 (not x), so round-off stays relative to the increment.
void reference_step(const Element& e, double h, double u0, double u1, double& uk_out, double& ud_out) {
  const double k0 = uk_out, d0 = ud_out;
  double uk = 0, ud = 0;  // increments
  auto rhs = [&](double t, double k, double d, double& dk, double& dd) {
    const double u = (u0 - k0 - d0) + (u1 - u0) * t / h;  // u - x0 terms, grouped before the increments
    const double f = e.k_m * (u - k - d);
    dk = (f - e.k_k * (k0 + k)) / e.c_k, dd = f / e.c_m;
  };
  const double fastest = (e.k_m + e.k_k) / e.c_k + e.k_m / e.c_m;
  const int n = std::max(4000, int(std::ceil(40 * fastest * h)));
  const double s = h / n;
  for (int i = 0; i < n; ++i) {
    const double t = i * s;
    double k1, d1, k2, d2, k3, d3, k4, d4;
    rhs(t, uk, ud, k1, d1);
    rhs(t + s / 2, uk + s / 2 * k1, ud + s / 2 * d1, k2, d2);
    rhs(t + s / 2, uk + s / 2 * k2, ud + s / 2 * d2, k3, d3);
    rhs(t + s, uk + s * k3, ud + s * d3, k4, d4);
    uk += s / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    ud += s / 6 * (d1 + 2 * d2 + 2 * d3 + d4);
  }
  uk_out = k0 + uk, ud_out = d0 + ud;
}

// Relative error of the element's state increment over one step against the RK4 reference.
double step_error(const Element& e, double h, burgers::Method method = burgers::Method::automatic) {
  const double scale = 1e-6, u0 = 1.0 * scale, u1 = 1.7 * scale;
  double k = 0.3 * scale, d = 0.5 * scale, kr = k, dr = d;
  burgers::advance(e, burgers::make_step(e, h, method), u0, u1, k, d);
  reference_step(e, h, u0, u1, kr, dr);
  // Relative to the increment, with a floor at the precision a stored state has (1e-15 of itself).
  const double dk = kr - 0.3 * scale, dd = dr - 0.5 * scale;
  return std::hypot(k - kr, d - dr) / (std::hypot(dk, dd) + 1e-15 * std::hypot(kr, dr));
}

}  // namespace

BOOST_AUTO_TEST_SUITE(element)

BOOST_AUTO_TEST_CASE(exact_step_matches_reference_integration) {
  const Element en = normal_of(micro40());
  const double tau = en.c_k / en.k_k;
  double worst = 0;
  for (double h : {1e-7, 1e-3, 1.0, 0.2 * tau, 5 * tau}) {
    const double err = step_error(en, h);
    BOOST_TEST_INFO("40 C normal element, h = " << h << " s");
    BOOST_TEST(err < 1e-9);
    worst = std::max(worst, err);
  }
  // Eigenvalues six orders of magnitude apart, and a step 1000 times the fast time constant.
  const Element stiff{1e6, 1e12, 1e10, 1e7};
  BOOST_TEST(step_error(stiff, 1.0) < 1e-9);
  worst = std::max(worst, step_error(stiff, 1.0));
  // Nearly coincident eigenvalues (relative gap 2e-5): the series branch, with and without squaring.
  const Element close{1.0, 1.0, 1e10, 1e10};
  BOOST_TEST(burgers::make_step(close, 50.0).series);
  for (double h : {0.1, 50.0}) {
    BOOST_TEST(step_error(close, h) < 1e-9);
    worst = std::max(worst, step_error(close, h));
  }
  // A locked (infinite) dashpot: a standard linear solid, and a Maxwell body with an elastic spring.
  const double inf = HUGE_VAL;
  BOOST_TEST(step_error({en.k_m, inf, en.k_k, en.c_k}, 0.2 * tau) < 1e-9);
  BOOST_TEST(step_error({en.k_m, en.c_m, en.k_k, inf}, 0.2 * tau) < 1e-9);
  std::printf("element: worst relative step error vs RK4 reference %.2e\n", worst);
}

BOOST_AUTO_TEST_CASE(closed_form_and_series_agree_where_both_apply) {
  const Element en = normal_of(micro40());
  for (double h : {1.0, 100.0, 2000.0}) {
    const auto a = burgers::make_step(en, h, burgers::Method::closed_form);
    const auto b = burgers::make_step(en, h, burgers::Method::series);
    for (int r = 0; r < 2; ++r) {
      BOOST_TEST(a.w[r] == b.w[r], tt::tolerance(1e-11));
      for (int c = 0; c < 2; ++c) BOOST_TEST(a.H[r][c] == b.H[r][c], tt::tolerance(1e-11));
    }
    BOOST_TEST(a.k_eff == b.k_eff, tt::tolerance(1e-11));
  }
}

BOOST_AUTO_TEST_CASE(a_linear_ramp_gives_the_same_force_at_any_step) {
  // Displacement-driven and linear in time: the step is exact, so 5 steps and 5000 steps agree.
  const Element en = normal_of(micro40());
  const double tau = en.c_k / en.k_k, rate = 1e-9;  // m/s
  auto end_force = [&](int steps, double duration) {
    const double h = duration / steps;
    const auto op = burgers::make_step(en, h);
    double k = 0, d = 0;
    for (int i = 0; i < steps; ++i) burgers::advance(en, op, rate * i * h, rate * (i + 1) * h, k, d);
    return burgers::force(en, rate * duration, k, d);
  };
  BOOST_TEST(end_force(5, 5 * tau) == end_force(5000, 5 * tau), tt::tolerance(1e-10));
  // After 50 Maxwell times (each step 10 of them) the force is the steady one, c_m * rate: the Maxwell
  // dashpot flows at the imposed rate and the Kelvin body is at rest.
  BOOST_TEST(end_force(5, 50 * en.c_m / en.k_m) == en.c_m * rate, tt::tolerance(1e-6));
}

BOOST_AUTO_TEST_SUITE_END()

namespace {

struct Errors {
  double normal = 0, shear = 0, normal_recovery = 0, shear_recovery = 0, force = 0;
};

// Creep at (F_n, F_s) from t = 0 and unloading at t1, prescribed force, through the plugin's C table.
Errors harness_creep_recovery(double dt_over_tau) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  ParamMap pm = burgers_params(c);
  pm["bonded_friction"].number = 0;  // a bond that never slips: pure viscoelastic creep in shear
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, pm), true, 1e-7);
  const Element en = normal_of(c), es = shear_of(c);
  const double tau = en.c_k / en.k_k, dt = dt_over_tau * tau, jump = 1e-9 * tau;
  const double Fn = 1.0, Fs = 0.3, t1 = 2 * tau;
  const double overlap0 = drv.overlap, shear0 = drv.shear;
  Errors e;
  auto check = [&](const creepdem_contact_output& out, double fn, double fs) {
    e.force = std::max({e.force, std::abs(out.normal_force - fn) / Fn, std::abs(out.shear_force[0] - fs) / Fn});
  };
  check(drv.step_force(jump, Fn, Fs), Fn, Fs);  // the load: an (almost) instantaneous step
  while (drv.time < t1 - 1e-6 * tau) {
    check(drv.step_force(dt, Fn, Fs), Fn, Fs);
    const double t = drv.time;
    e.normal = std::max(e.normal, rel_err(drv.overlap - overlap0, Fn * burgers::creep_compliance(en, t)));
    e.shear = std::max(e.shear, rel_err(drv.shear - shear0, Fs * burgers::creep_compliance(es, t)));
  }
  const double t_unload = drv.time;
  check(drv.step_force(jump, 0, 0), 0, 0);
  while (drv.time < 5 * tau - 1e-6 * tau) {
    check(drv.step_force(dt, 0, 0), 0, 0);
    const double t = drv.time;
    const double un = Fn * (burgers::creep_compliance(en, t) - burgers::creep_compliance(en, t - t_unload));
    const double us = Fs * (burgers::creep_compliance(es, t) - burgers::creep_compliance(es, t - t_unload));
    e.normal_recovery = std::max(e.normal_recovery, rel_err(drv.overlap - overlap0, un));
    e.shear_recovery = std::max(e.shear_recovery, rel_err(drv.shear - shear0, us));
  }
  return e;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(prescribed_force)

BOOST_AUTO_TEST_CASE(creep_and_recovery_match_closed_form_at_small_and_large_steps) {
  for (double frac : {0.005, 0.2}) {
    const Errors e = harness_creep_recovery(frac);
    BOOST_TEST_INFO("dt = " << frac << " retardation times");
    BOOST_TEST(e.force < 1e-9);  // the secant solve hit the target force: the force is affine in u
    BOOST_TEST(e.normal < 5e-3);
    BOOST_TEST(e.shear < 5e-3);
    BOOST_TEST(e.normal_recovery < 5e-3);
    BOOST_TEST(e.shear_recovery < 5e-3);
    std::printf("harness dt = %.3f tau: max rel err creep normal %.2e shear %.2e, recovery normal %.2e shear %.2e\n",
                frac, e.normal, e.shear, e.normal_recovery, e.shear_recovery);
  }
}

BOOST_AUTO_TEST_SUITE_END()

BOOST_AUTO_TEST_SUITE(contact_behaviour)

BOOST_AUTO_TEST_CASE(parameters_are_validated) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  ParamMap pm = burgers_params(c);
  BOOST_TEST(test::resolve(plugin, pm).size() == 10u);
  ParamMap missing = pm;
  missing.erase("c_kn");
  BOOST_CHECK_THROW(test::resolve(plugin, missing), Error);
  ParamMap zero = pm;
  zero["k_mn"].number = 0.0;
  BOOST_CHECK_THROW(test::resolve(plugin, zero), Error);
  ParamMap half = pm;
  half["bonded_friction"].number = 0.5;
  BOOST_CHECK_THROW(test::resolve(plugin, half), Error);
  double kn = 0, ks = 0;
  const auto p = test::resolve(plugin, pm);
  plugin.info().contact->stiffness(p.data(), &kn, &ks);
  BOOST_TEST(kn == c.k_mn, tt::tolerance(1e-15));
  BOOST_TEST(ks == c.k_ms, tt::tolerance(1e-15));
  BOOST_TEST(p[8] == 0.7, tt::tolerance(1e-15));  // the paper's friction is the default
}

BOOST_AUTO_TEST_CASE(stored_energy_of_the_two_springs) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const Element en = normal_of(c);
  const double tau = en.c_k / en.k_k, F = 2.0;
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, burgers_params(c)), false, 0.0);
  drv.step_force(1e-9 * tau, F, 0);
  BOOST_TEST(drv.stored_energy() == F * F / (2 * en.k_m), tt::tolerance(1e-6));  // Maxwell spring only
  for (int i = 0; i < 200; ++i) drv.step_force(0.1 * tau, F, 0);  // 20 tau: the Kelvin spring carries F
  BOOST_TEST(drv.stored_energy() == F * F / (2 * en.k_m) + F * F / (2 * en.k_k), tt::tolerance(1e-6));
}

BOOST_AUTO_TEST_CASE(coulomb_slip_caps_the_shear_force_and_keeps_the_elements_consistent) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const double mu = 0.7, u = 1e-6, h = 1e-3;
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, burgers_params(c, mu)), false, 0.0);
  creepdem_contact_output out{};
  for (int i = 0; i < 20; ++i) out = drv.step_motion(h, u, 0.2e-6);  // 4 um of shear: far past the cap
  const double cap = mu * out.normal_force;
  BOOST_TEST(out.normal_force > 0);
  BOOST_TEST(out.shear_force[0] == cap, tt::tolerance(1e-12));
  // Of the 4 um imposed, only what the capped force stretches stays in the element; the rest is slip.
  BOOST_TEST(drv.history[0] == cap / c.k_ms, tt::tolerance(1e-3));
  BOOST_TEST(drv.shear > 1.5 * drv.history[0]);
  // Reversing by delta unloads elastically from the capped force (the slip has left the spring).
  const double delta = 0.01 * cap / c.k_ms;
  out = drv.step_motion(1e-6, u, -delta);
  BOOST_TEST((cap - out.shear_force[0]) == c.k_ms * delta, tt::tolerance(1e-4));
}

BOOST_AUTO_TEST_CASE(unbonded_contact_never_pulls_and_recovers_freely) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const Element en = normal_of(c);
  const double tau = en.c_k / en.k_k, quick = 1e-9 * tau, u = 1e-6;
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, burgers_params(c)), false, 0.0);
  drv.step_motion(quick, u, 0);
  for (int i = 0; i < 20; ++i) drv.step_motion(0.1 * tau, u, 0);  // held 2 tau: creep-relaxation
  auto out = drv.step_motion(quick, 1e-9, 0);                      // pulled back almost out of contact
  BOOST_TEST(out.normal_force == 0.0);
  BOOST_TEST(drv.stored_energy() > 0);  // the Kelvin spring still holds its deformation
  // The free length l = u_k + u_d seen on pushing back: the Kelvin part decays with exp(-t/tau) while the
  // dashpot keeps its flow. Compare pushing back at once, after 1 tau and after 12 tau free.
  auto free_length_after = [&](double t_free) {
    test::ContactDriver d = drv;
    for (double t = 0; t < t_free - 1e-9; t += 0.05 * tau) {
      const auto o = d.step_motion(0.05 * tau, 1e-9, 0);
      BOOST_TEST(o.normal_force == 0.0);
    }
    const auto o = d.step_motion(quick, u, 0);
    BOOST_TEST(o.normal_force > 0);
    return u - o.normal_force / en.k_m;
  };
  const double l0 = free_length_after(0), l1 = free_length_after(tau), l12 = free_length_after(12 * tau);
  BOOST_TEST(l0 > l1);
  BOOST_TEST(l1 > l12);
  BOOST_TEST(l12 > 0);  // the Maxwell dashpot's flow is permanent
  const double expected = (std::exp(-1.0) - std::exp(-12.0)) / (1 - std::exp(-12.0));
  BOOST_TEST((l1 - l12) / (l0 - l12) == expected, tt::tolerance(1e-6));
}

BOOST_AUTO_TEST_CASE(interleaved_parameter_sets_and_steps_do_not_mix) {
  // The plugin caches step operators per thread: interleaving two parameter sets and two steps must give
  // what each contact gives alone.
  const auto plugin = test::load_contact_plugin("burgers");
  const auto p40 = test::resolve(plugin, burgers_params(micro40()));
  const auto p25 = test::resolve(plugin, burgers_params(mortar_mortar_micro(table2(25), 0.5, 1e-3)));
  auto run = [&](test::ContactDriver& d, int i) { return d.step_force(i % 2 ? 10.0 : 3.0, 1.0, 0.2).normal_force; };
  test::ContactDriver a(plugin.info(), p40, true, 0.0), b(plugin.info(), p25, true, 0.0);
  test::ContactDriver a_alone = a, b_alone = b;
  for (int i = 0; i < 50; ++i) run(a, i), run(b, i);
  for (int i = 0; i < 50; ++i) run(a_alone, i);
  for (int i = 0; i < 50; ++i) run(b_alone, i);
  BOOST_TEST(a.overlap == a_alone.overlap, tt::tolerance(1e-14));
  BOOST_TEST(b.overlap == b_alone.overlap, tt::tolerance(1e-14));
  BOOST_TEST(a.overlap > b.overlap * 1.2);  // 40 C is softer than 25 C
}

BOOST_AUTO_TEST_CASE(bonded_contact_carries_tension) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const double overlap0 = 2e-7, quick = 1e-6;
  test::ContactDriver drv(plugin.info(), test::resolve(plugin, burgers_params(c)), true, overlap0);
  const auto out = drv.step_motion(quick, overlap0 - 1e-7, 0);  // 0.1 um of tension from the bonded state
  BOOST_TEST(out.normal_force == -c.k_mn * 1e-7, tt::tolerance(1e-6));
}

BOOST_AUTO_TEST_SUITE_END()

namespace {

struct WorldCreep {
  double max_err = 0, max_err_recovery = 0, max_err_shear = 0;
};

constexpr double kRadius = 0.5e-3, kDensity = 2300;

// Masses are scaled so the natural period is tau/1000, with local damping 0.7. Local damping cannot remove
// an oscillation whose velocity amplitude is below the creep velocity (sign(v) never flips, so it does no
// work): a residual ripple of about v_creep / omega stays, 2e-3 of the creep displacement at a period of
// tau/300 and below 1e-3 at tau/1000. That ripple, not the contact law, sets the error of these tests.
constexpr double kPeriodOverTau = 1e-3;

// Sphere 1 rests on the fixed sphere 0; gravity on it is the constant force F (t = 0 .. t1), then off.
WorldCreep world_normal_creep(bool bonded, double t1_over_tau) {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const Element en = normal_of(c);
  const double tau = en.c_k / en.k_k, F = 1.0, period = kPeriodOverTau * tau;
  World w;
  test::place_pair(w, kRadius, kDensity, 1e-12);
  w.particles.fixed[0] = 1;
  test::use_model(w, plugin, test::resolve(plugin, burgers_params(c)));
  w.scale_masses(test::mass_factor_for_period(w.particles.mass[1], en.k_m, period));
  w.settings.dt = period / 30;
  w.settings.local_damping = 0.7;
  w.settings.gravity = Vec3(0, 0, -F / w.particles.mass[1]);
  if (bonded) {
    BOOST_TEST(w.bond_current_contacts() == 1u);
    w.reassign_contact_models();  // re-created as bonded: stress-free at overlap0 = 1e-12 m
  }
  w.compute_forces();
  const double t1 = t1_over_tau * tau, window = 0.02 * tau;  // checked from 20 periods after a load change
  WorldCreep r;
  bool unloaded = false;
  while (w.time < 5 * tau) {
    w.step();
    if (!unloaded && w.time >= t1) w.settings.gravity.setZero(), unloaded = true;
    const double t = w.time;
    const double overlap = 2 * kRadius - (w.particles.pos[1] - w.particles.pos[0]).norm();
    if (!unloaded && t > window) r.max_err = std::max(r.max_err, rel_err(overlap, F * burgers::creep_compliance(en, t)));
    if (unloaded && t > t1 + window) {
      const double u = F * (burgers::creep_compliance(en, t) - burgers::creep_compliance(en, t - t1));
      r.max_err_recovery = std::max(r.max_err_recovery, rel_err(overlap - (bonded ? 1e-12 : 0.0), u));
    }
  }
  return r;
}

// A sphere on a fixed wall under gravity with a tangential component: normal and shear creep at once.
WorldCreep world_shear_creep() {
  const auto plugin = test::load_contact_plugin("burgers");
  const BurgersMicro c = micro40();
  const Element en = normal_of(c), es = shear_of(c);
  const double tau = es.c_k / es.k_k, Fn = 1.0, Fs = 0.3, period = kPeriodOverTau * tau;
  World w;
  Wall floor;
  floor.name = "floor";
  w.walls.push_back(floor);
  w.particles.add_sphere(Vec3(0, 0, kRadius - 1e-12), kRadius, kDensity, kMortar);
  test::use_model(w, plugin, test::resolve(plugin, burgers_params(c)));
  w.scale_masses(test::mass_factor_for_period(w.particles.mass[0], es.k_m, period));  // the softer spring
  w.settings.dt = period / 40;
  w.settings.local_damping = 0.7;
  w.settings.rotation = false;  // the shear force's torque would roll the sphere
  const double m = w.particles.mass[0];
  w.settings.gravity = Vec3(Fs / m, 0, -Fn / m);
  const Vec3 x0 = w.particles.pos[0];
  w.compute_forces();
  WorldCreep r;
  while (w.time < 5 * tau) {
    w.step();
    const double t = w.time;
    if (t <= 0.02 * tau) continue;
    const Vec3 dx = w.particles.pos[0] - x0;
    r.max_err = std::max(r.max_err, rel_err(1e-12 - dx[2], Fn * burgers::creep_compliance(en, t)));
    r.max_err_shear = std::max(r.max_err_shear, rel_err(dx[0], Fs * burgers::creep_compliance(es, t)));
  }
  return r;
}

}  // namespace

BOOST_AUTO_TEST_SUITE(world)

BOOST_AUTO_TEST_CASE(two_sphere_normal_creep_matches_closed_form) {
  const WorldCreep r = world_normal_creep(false, 10.0);  // never unloaded within the 5 tau
  BOOST_TEST(r.max_err < 5e-3);
  std::printf("world normal creep (unbonded, t in [0.02, 5] tau): max rel err %.2e\n", r.max_err);
}

BOOST_AUTO_TEST_CASE(two_sphere_bonded_creep_and_recovery_match_closed_form) {
  const WorldCreep r = world_normal_creep(true, 2.0);
  BOOST_TEST(r.max_err < 5e-3);
  BOOST_TEST(r.max_err_recovery < 5e-3);
  std::printf("world bonded creep [0.02, 2] tau: max rel err %.2e; recovery [2.02, 5] tau: %.2e\n", r.max_err,
              r.max_err_recovery);
}

BOOST_AUTO_TEST_CASE(sphere_on_wall_shear_creep_matches_closed_form) {
  const WorldCreep r = world_shear_creep();
  BOOST_TEST(r.max_err < 5e-3);
  BOOST_TEST(r.max_err_shear < 5e-3);
  std::printf("world sphere-on-wall creep [0.02, 5] tau: max rel err normal %.2e shear %.2e\n", r.max_err,
              r.max_err_shear);
}

BOOST_AUTO_TEST_SUITE_END()
