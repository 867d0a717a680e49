// The `linear` contact law in a World: a head-on collision of two free spheres against the closed form of
// a damped linear spring, and energy conservation without damping.
//
// limit_damping = 0: F = k d + m_eff gamma_n dd/dt for d > 0, so d'' + gamma_n d' + omega0^2 d = 0
// (omega0^2 = k/m_eff), d(t) = v/omega_d exp(-beta t) sin(omega_d t), beta = gamma_n/2,
// omega_d = sqrt(omega0^2 - beta^2): the contact lasts t_c = pi/omega_d, e = exp(-beta t_c).
// limit_damping = 1: F = max(0, k d + m_eff gamma_n dd/dt). The force reaches zero at t* with
// tan(omega_d t*) = -2 beta omega_d / (omega0^2 - 2 beta^2); the spheres then part at the speed they have,
// e = exp(-beta t*) (beta/omega_d sin - cos)(omega_d t*), and the overlap closes at t* + d(t*)/(e v).
//
// Both are checked within 1% at dt = t_c/1000 for zeta up to 0.4, and at dt = t_c/50 for zeta = 0.05.
// At t_c/50 with heavier damping the engine is first-order accurate only: the force loop sees the
// half-step velocity v(n+1/2) (velocity Verlet, as LAMMPS), which raises the effective damping by about
// gamma_n dt / 2 = zeta omega0 dt (2.5% at zeta = 0.4, t_c/50); with limit_damping = 0 the tensile force
// also jumps to zero at parting, which the step smears over up to dt. The printed numbers show both.
#define BOOST_TEST_MODULE linear_contact
#include <boost/test/unit_test.hpp>

#include <cstdio>

#include "contact_harness.hpp"

namespace tt = boost::test_tools;
using namespace creepdem;
using creepdem::test::OneThread;
BOOST_TEST_GLOBAL_FIXTURE(OneThread);

namespace {

struct Collision {
  double restitution = 0, duration = 0;  // measured: separating / approaching speed; overlap > 0 time
  double e_closed = 0, t_closed = 0;     // the closed form for the chosen limit_damping
  double max_energy_drift = 0;           // max |E(t) - E(0)| / E(0), kinetic + stored
};

// Spheres of radius 1 mm approach head-on along x at 0.1 m/s each; dt = t_c / steps_per_contact with
// t_c = pi / omega_d.
Collision collide(double zeta, int steps_per_contact, bool limit_damping) {
  const auto plugin = test::load_contact_plugin("linear");
  const double r = 1e-3, rho = 2600, k = 1e5, v = 0.1;
  World w;
  w.particles.add_sphere(Vec3(0, 0, 0), r, rho, kMortar);
  w.particles.add_sphere(Vec3(2 * r + 1e-5, 0, 0), r, rho, kMortar);
  w.particles.vel[0] = Vec3(v, 0, 0);
  w.particles.vel[1] = Vec3(-v, 0, 0);
  const double m_eff = w.particles.mass[0] / 2, omega0 = std::sqrt(k / m_eff);
  const double gamma = 2 * zeta * omega0, beta = gamma / 2;
  const double omega_d = std::sqrt(omega0 * omega0 - beta * beta);
  Collision c;
  if (!limit_damping) {
    c.t_closed = M_PI / omega_d;
    c.e_closed = std::exp(-beta * c.t_closed);
  } else {
    const double phi = M_PI - std::atan2(2 * beta * omega_d, omega0 * omega0 - 2 * beta * beta);
    const double t_star = phi / omega_d, decay = std::exp(-beta * t_star);
    c.e_closed = decay * (beta / omega_d * std::sin(phi) - std::cos(phi));
    const double d_star = 2 * v / omega_d * decay * std::sin(phi);  // overlap left when the force ends
    c.t_closed = t_star + d_star / (2 * v * c.e_closed);
  }
  test::use_model(w, plugin,
                  test::resolve(plugin, test::numbers({{"k_n", k}, {"gamma_n", gamma},
                                                       {"limit_damping", limit_damping ? 1.0 : 0.0}})));
  w.settings.dt = M_PI / omega_d / steps_per_contact;
  w.settings.rotation = false;
  w.compute_forces();
  const double e0 = w.kinetic_energy();
  // Crossings of the contact distance 2r; positions are linear in time within a step (drift).
  double t_in = -1, t_out = -1, gap_prev = (w.particles.pos[1] - w.particles.pos[0]).norm() - 2 * r;
  while (t_out < 0 || w.time < t_out + 5 * w.settings.dt) {
    const double t_prev = w.time;
    w.step();
    const double gap = (w.particles.pos[1] - w.particles.pos[0]).norm() - 2 * r;
    const double at = t_prev + w.settings.dt * gap_prev / (gap_prev - gap);
    if (gap_prev > 0 && gap <= 0) t_in = at;
    if (gap_prev <= 0 && gap > 0) t_out = at;
    gap_prev = gap;
    c.max_energy_drift = std::max(c.max_energy_drift, std::abs(w.kinetic_energy() + w.stored_energy() - e0) / e0);
    if (w.time > 10 * c.t_closed) throw std::runtime_error("the spheres did not separate");
  }
  c.duration = t_out - t_in;
  c.restitution = (w.particles.vel[1][0] - w.particles.vel[0][0]) / (2 * v);
  return c;
}

void report(const char* what, double zeta, int steps, const Collision& c) {
  std::printf("linear %s zeta %.2f dt = t_c/%d: e = %.5f (closed %.5f, rel err %.2e), duration rel err %.2e\n", what,
              zeta, steps, c.restitution, c.e_closed, test::rel_err(c.restitution, c.e_closed),
              test::rel_err(c.duration, c.t_closed));
}

}  // namespace

void check_collisions(const char* what, bool limit_damping) {
  for (double zeta : {0.05, 0.2, 0.4}) {
    for (int steps : {50, 1000}) {
      const Collision c = collide(zeta, steps, limit_damping);
      report(what, zeta, steps, c);
      if (steps == 50 && zeta > 0.1) continue;  // first order in zeta omega0 dt: see the top of the file
      BOOST_TEST_INFO(what << ": zeta = " << zeta << ", dt = t_c/" << steps);
      BOOST_TEST(c.restitution == c.e_closed, tt::tolerance(1e-2));
      BOOST_TEST(c.duration == c.t_closed, tt::tolerance(1e-2));
    }
  }
}

BOOST_AUTO_TEST_CASE(dashpot_collision_matches_closed_form) { check_collisions("dashpot", false); }

BOOST_AUTO_TEST_CASE(clipped_dashpot_collision_matches_closed_form) { check_collisions("clipped", true); }

BOOST_AUTO_TEST_CASE(undamped_collision_conserves_energy) {
  const Collision c = collide(0.0, 50, false);
  BOOST_TEST(c.max_energy_drift < 1e-3);
  BOOST_TEST(c.restitution == 1.0, tt::tolerance(1e-3));
  BOOST_TEST(c.duration == c.t_closed, tt::tolerance(1e-2));
  std::printf("linear undamped dt = t_c/50: max energy drift %.2e, e = %.6f, duration rel err %.2e\n",
              c.max_energy_drift, c.restitution, test::rel_err(c.duration, c.t_closed));
}
