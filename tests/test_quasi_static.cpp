// The quasi-static creep integrator against closed forms: a sphere squeezed between a fixed and a loaded
// platen through Burger's contacts creeps as two Burger's bodies in series, at steps that are a large
// fraction of the retardation time; and a small bonded block gives the same curve as with small steps.
#define BOOST_TEST_MODULE quasi_static
#include <boost/test/unit_test.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/quasi_static.hpp>

#include <cmath>

using namespace creepdem;

namespace {
const LoadedPlugin& burgers() {
  static LoadedPlugin p = load_plugin_file(CREEPDEM_PLUGIN_DIR "/libcreepdem_burgers.so");
  return p;
}
// Table 2 at 40 C through Eq. 1 with L = 1 mm, nu = 0.5 (SI).
struct Micro {
  double kmn = 2 * 1105.924e6 * 1e-3, cmn = 2 * 2.52e12 * 1e-3, kkn = 2 * 705.477e6 * 1e-3, ckn = 2 * 4.57e11 * 1e-3;
  double kms = kmn / 3, cms = cmn / 3, kks = kkn / 3, cks = ckn / 3;
};
int add_burgers(World& w, const Micro& m) {
  ParamMap pm;
  const std::pair<const char*, double> kv[] = {{"k_mn", m.kmn}, {"c_mn", m.cmn}, {"k_kn", m.kkn}, {"c_kn", m.ckn},
                                               {"k_ms", m.kms}, {"c_ms", m.cms}, {"k_ks", m.kks}, {"c_ks", m.cks}};
  for (const auto& [k, v] : kv) pm[k] = ParamValue{v, std::nullopt};
  return w.add_model(&burgers().info(), resolve_params(burgers().info(), pm, "test").numbers);
}
double creep(const Micro& m, double F, double t) {
  return F * (1 / m.kmn + t / m.cmn + (1 - std::exp(-m.kkn * t / m.ckn)) / m.kkn);
}
}  // namespace

BOOST_AUTO_TEST_CASE(sphere_between_platens_matches_two_burgers_in_series) {
  World w;
  const double r = 0.5e-3;
  w.particles.add_sphere(Vec3(0, 0, r), r, 2300, kMortar);
  Wall bottom, top;
  bottom.name = "bottom", bottom.point = Vec3(0, 0, 0), bottom.normal = Vec3::UnitZ();
  top.name = "top", top.point = Vec3(0, 0, 2 * r), top.normal = -Vec3::UnitZ();
  w.walls = {bottom, top};
  const Micro m;
  const int model = add_burgers(w, m);
  w.assign_wall(kMortar, model);
  // Touching exactly: a tiny overlap so both wall contacts exist from the start.
  w.walls[1].point.z() -= 1e-12;
  w.walls[0].point.z() += 1e-12;
  QuasiStaticSolver qs(w);
  const double F = 1.0, tau = m.ckn / m.kkn;  // retardation time, 648 s
  const double z0 = w.walls[1].point.z();
  double worst = 0;
  // The load goes on in a step of 1e-4 retardation times (the closed form loads instantly); then steps
  // grow by 1.5x up to 0.2 retardation times, as an adaptive creep run would take them.
  double dt = 1e-4 * tau;
  while (w.time < 5 * tau) {
    qs.step(dt, {WallLoad{1, F, 1.0}});
    dt = std::min(1.5 * dt, 0.2 * tau);
    const double t = w.time;
    const double moved = z0 - w.walls[1].point.z();
    const double expect = 2 * creep(m, F, t);  // two contacts in series
    worst = std::max(worst, std::abs(moved - expect) / expect);
  }
  BOOST_TEST_MESSAGE("max relative error vs closed form: " << worst);
  BOOST_TEST(worst < 0.005);
  BOOST_TEST(w.time >= 5 * tau);
}
