// Balance and objectivity of contact forces, for the `linear` and `burgers` laws, in a World.
//
// The two spheres are held (particles.fixed) and moved by hand each step (positions, velocities, spins),
// so the contact sees exactly the prescribed motion: first a normal overlap and a shear displacement
// (load), then a rigid-body rotation of the pair (v = w x r about the pair's centre, omega = w) through
// 90 degrees. The relative velocity at the contact is then zero; the forces must keep their magnitudes
// and the shear force must turn with the pair (also about an axis with a part along the normal: twist),
// compared with a twin pair held still for the same time (the burgers law relaxes a little meanwhile).
#define BOOST_TEST_MODULE contact_objectivity
#include <boost/test/unit_test.hpp>
#include <creepdem/macro_micro.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "contact_harness.hpp"

namespace tt = boost::test_tools;
using namespace creepdem;
using creepdem::test::OneThread;
BOOST_TEST_GLOBAL_FIXTURE(OneThread);

namespace {

constexpr double kR = 0.5e-3, kRho = 2300, kDt = 1e-6;
constexpr double kOverlap = 1e-6, kShear = 2e-7;  // m: the load
constexpr int kLoadSteps = 100, kTurnSteps = 2000;

struct Law {
  const char* name;
  ParamMap params;
};

std::vector<Law> laws() {
  const BurgersMicro c = mortar_mortar_micro(table2(40), kPaperMortarPoisson, kPaperBeamLength);
  return {{"linear", test::numbers({{"k_n", 2e6}, {"k_s", 8e5}, {"friction", 0.7}})},
          {"burgers", burgers_params(c)}};
}

struct Pair {
  World w;
  long k = -1;  // the pair's index in the pair list
};

// Two held spheres along z with overlap kOverlap; sphere 1 is then slid along x by kShear (a bonded contact).
void load_pair(Pair& p, const LoadedPlugin& plugin, const ParamMap& params) {
  World& w = p.w;
  test::place_pair(w, kR, kRho, kOverlap);
  w.particles.fixed[0] = w.particles.fixed[1] = 1;
  test::use_model(w, plugin, test::resolve(plugin, params));
  w.settings.dt = kDt;
  BOOST_TEST(w.bond_current_contacts() == 1u);
  const Vec3 v(kShear / (kLoadSteps * kDt), 0, 0);
  for (int s = 0; s < kLoadSteps; ++s) {
    w.particles.pos[1] += v * kDt;
    w.particles.vel[1] = v;
    w.step();
  }
  w.particles.vel[1].setZero();
  p.k = test::find_pair(w, 0, 1);
  BOOST_REQUIRE(p.k >= 0);
}

// One step of rigid rotation about the pair's centre at angular velocity `omega` (zero: held still).
void turn_step(World& w, const Vec3& omega) {
  auto& P = w.particles;
  const Vec3 c = 0.5 * (P.pos[0] + P.pos[1]);
  const double angle = omega.norm() * kDt;
  const Mat3 R = angle > 0 ? Mat3(Eigen::AngleAxisd(angle, omega.normalized())) : Mat3::Identity();
  for (int i = 0; i < 2; ++i) {
    P.pos[i] = c + R * (P.pos[i] - c);
    P.vel[i] = omega.cross(P.pos[i] - c);
    P.omega[i] = omega;
  }
  w.step();
}

}  // namespace

BOOST_AUTO_TEST_CASE(forces_and_moments_on_the_pair_balance) {
  for (const Law& law : laws()) {
    const auto plugin = test::load_contact_plugin(law.name);
    Pair p;
    load_pair(p, plugin, law.params);
    const auto& P = p.w.particles;
    const double f = P.force[0].norm();
    BOOST_TEST_INFO("law " << law.name);
    BOOST_TEST(p.w.pairs.fn[p.k] > 0);
    BOOST_TEST(p.w.pairs.fs[p.k].norm() > 0.05 * p.w.pairs.fn[p.k]);  // a real shear load
    BOOST_TEST((P.force[0] + P.force[1]).norm() <= 1e-14 * f);
    // Angular momentum: the contact's moments about the origin cancel too.
    const Vec3 m = P.torque[0] + P.torque[1] + P.pos[0].cross(P.force[0]) + P.pos[1].cross(P.force[1]);
    BOOST_TEST(m.norm() <= 1e-12 * f * kR);
    std::printf("%s: |F0 + F1| / |F0| = %.1e, |M| / (|F0| R) = %.1e\n", law.name,
                (P.force[0] + P.force[1]).norm() / f, m.norm() / (f * kR));
  }
}

BOOST_AUTO_TEST_CASE(rigid_rotation_keeps_force_magnitudes) {
  const double rate = (M_PI / 2) / (kTurnSteps * kDt);  // 90 degrees over the turn
  // Tumbling (the normal turns 90 degrees about an axis in the tangent plane), and an axis with a twist part.
  const Vec3 axes[] = {Vec3(0, 1, 0), Vec3(0.6, 0.0, 0.8), Vec3(1, 1, 1).normalized()};
  for (const Law& law : laws()) {
    const auto plugin = test::load_contact_plugin(law.name);
    Pair still;
    load_pair(still, plugin, law.params);
    std::vector<double> fn_ref, fs_ref;  // the twin held still, step by step
    for (int s = 0; s < kTurnSteps; ++s) {
      turn_step(still.w, Vec3::Zero());
      fn_ref.push_back(still.w.pairs.fn[still.k]);
      fs_ref.push_back(still.w.pairs.fs[still.k].norm());
    }
    for (const Vec3& axis : axes) {
      Pair p;
      load_pair(p, plugin, law.params);
      const Vec3 normal0 = p.w.pairs.normal[p.k], fs0 = p.w.pairs.fs[p.k];
      double worst_n = 0, worst_s = 0;
      for (int s = 0; s < kTurnSteps; ++s) {
        turn_step(p.w, rate * axis);
        worst_n = std::max(worst_n, test::rel_err(p.w.pairs.fn[p.k], fn_ref[s]));
        worst_s = std::max(worst_s, test::rel_err(p.w.pairs.fs[p.k].norm(), fs_ref[s]));
      }
      BOOST_TEST_INFO("law " << law.name << ", axis " << axis.transpose());
      const Mat3 R(Eigen::AngleAxisd(M_PI / 2, axis));
      BOOST_TEST((p.w.pairs.normal[p.k] - R * normal0).norm() < 1e-9);  // the pair did turn 90 degrees
      const double turned = std::acos(std::clamp(p.w.pairs.fs[p.k].normalized().dot(fs0.normalized()), -1.0, 1.0));
      BOOST_TEST(worst_n < 1e-2);
      BOOST_TEST(worst_s < 1e-2);
      // The shear force turns with the pair, also about an axis with a twist part (spin about the normal
      // turns the stored shear, forces.cpp); the still twin's magnitude, since burgers relaxes meanwhile.
      BOOST_TEST((p.w.pairs.fs[p.k] - R * fs0 * (fs_ref.back() / fs0.norm())).norm() < 1e-3 * fs_ref.back());
      std::printf("%s, axis (%.2f %.2f %.2f): max rel diff to the still twin |F_n| %.1e, |F_s| %.1e over 90 deg; "
                  "F_s turned %.2f deg, direction error vs R F_s0 %.1e\n",
                  law.name, axis[0], axis[1], axis[2], worst_n, worst_s, turned * 180 / M_PI,
                  (p.w.pairs.fs[p.k] - R * fs0).norm() / fs0.norm());
    }
  }
}
