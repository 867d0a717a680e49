// World::advance(n) fuses each step's last kick with the next step's first kick and drift (one pass over the
// particles between steps instead of two, three with a deforming box). It must be step() n times to the bit:
//  - walls (one a servo), two-sphere clumps, a fixed sphere, gravity: with and without local damping and
//    rotation, advance(300), advance in uneven runs and 300 step() calls give the same state, every bit, with
//    neighbour rebuilds inside the runs; and the same without the clumps (advance() then takes the largest
//    displacement for the rebuild test from its pass between steps, not from a pass of its own);
//  - a periodic box deformed along x and z (World::set_box_deformation): the same, and its lengths follow
//    L0 exp(rate t) about the centre, with particles that touch nothing keeping their fractional coordinates;
//  - the virial's contact part, now taken from the last force evaluation's normals and overlaps, equals the
//    one from the positions it was computed at.
#define BOOST_TEST_MODULE fused_steps
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/world.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

using namespace creepdem;

namespace {

constexpr double kDensity = 2500;

const LoadedPlugin& linear_plugin() {
  static const LoadedPlugin p = load_plugin_file(CREEPDEM_PLUGIN_DIR "/libcreepdem_linear.so");
  return p;
}

int linear_model(World& w, double kn) {
  const auto params = resolve_params(linear_plugin().info(),
                                     {{"k_n", {kn, {}}}, {"k_s", {0.4 * kn, {}}}, {"friction", {0.5, {}}},
                                      {"gamma_n", {1e3, {}}}},
                                     "test");
  return w.add_model(&linear_plugin().info(), params.numbers);
}

// Spheres packed in layers into a 6 mm square column of walls, under a servo-controlled lid; every fifth
// sphere has a partner in a clump (with_clumps), and one sphere on the floor is fixed.
World walled_column(double damping, bool rotation, bool with_clumps = true) {
  World w;
  const int model = linear_model(w, 5e3);
  w.assign(kAggregate, kAggregate, model);
  w.assign_wall(kAggregate, model);
  const double side = 6e-3;
  auto wall = [&](Vec3 point, Vec3 normal) {
    Wall x;
    x.point = point, x.normal = normal;
    w.walls.push_back(x);
    return &w.walls.back();
  };
  wall(Vec3::Zero(), Vec3::UnitZ());
  wall(Vec3::Zero(), Vec3::UnitX()), wall(Vec3(side, 0, 0), -Vec3::UnitX());
  wall(Vec3::Zero(), Vec3::UnitY()), wall(Vec3(0, side, 0), -Vec3::UnitY());
  Wall* lid = wall(Vec3(0, 0, 5e-3), -Vec3::UnitZ());
  lid->servo.active = true, lid->servo.target_stress = 200, lid->servo.area = side * side;
  lid->servo.max_speed = 0.05;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int n = 0;
  for (int layer = 0; layer < 6; ++layer)
    for (int a = 0; a < 7; ++a)
      for (int b = 0; b < 7; ++b, ++n) {
        const double r = 0.42e-3 * (1 + 0.1 * u(rng));  // most touch their neighbours
        const Vec3 x(0.5e-3 + 0.8e-3 * a + 0.05e-3 * u(rng), 0.5e-3 + 0.8e-3 * b + 0.05e-3 * u(rng),
                     0.4e-3 + 0.75e-3 * layer);
        const int p = w.particles.add_sphere(x, r, kDensity, kAggregate);
        w.particles.vel[size_t(p)] = Vec3(u(rng), u(rng), u(rng)) * 0.02;
        if (with_clumps && n % 5 == 0 && a < 6) {
          const int partner = w.particles.add_sphere(x + Vec3(0.35e-3, 0, 0), 0.2e-3, kDensity, kAggregate);
          w.add_clump({p, partner}, kDensity, 24);
        }
      }
  w.particles.fixed[0] = 1;
  w.settings.gravity = Vec3(0, 0, -9.81);
  w.settings.local_damping = damping;
  w.settings.rotation = rotation;
  w.settings.dt = 2e-6;
  w.settings.skin = 4e-6;  // a neighbour rebuild every few tens of steps, inside advance()'s runs too
  return w;
}

// Spheres on a jittered cubic lattice of 1 mm in a periodic box of 6 mm, slightly overlapping, moving.
World periodic_lattice(double spacing_factor) {
  World w;
  w.assign(kAggregate, kAggregate, linear_model(w, 1e4));
  const int cells = 6;
  const double a = 1e-3 * spacing_factor;
  w.box.enabled = true;
  w.box.lo = Vec3::Zero();
  w.box.hi = Vec3::Constant(cells * a);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < cells; ++i)
    for (int j = 0; j < cells; ++j)
      for (int k = 0; k < cells; ++k) {
        const Vec3 x = a * (Vec3(i + 0.5, j + 0.5, k + 0.5) + 0.02 * Vec3(u(rng), u(rng), u(rng)));
        const int p = w.particles.add_sphere(x, 0.51e-3, kDensity, kAggregate);
        if (spacing_factor < 1.5) w.particles.vel[size_t(p)] = 0.01 * Vec3(u(rng), u(rng), u(rng));
      }
  w.settings.gravity = Vec3::Zero();
  w.settings.dt = 1e-6;
  w.settings.skin = 10e-6;
  return w;
}

bool same_bits(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}

// Everything a step changes, to compare bit for bit.
void require_same_state(const World& a, const World& b) {
  BOOST_REQUIRE_EQUAL(a.step_count, b.step_count);
  BOOST_CHECK_EQUAL(a.neighbor_builds, b.neighbor_builds);
  BOOST_CHECK(std::memcmp(&a.time, &b.time, sizeof(double)) == 0);
  BOOST_CHECK(same_bits(a.particles.pos, b.particles.pos));
  BOOST_CHECK(same_bits(a.particles.vel, b.particles.vel));
  BOOST_CHECK(same_bits(a.particles.omega, b.particles.omega));
  BOOST_CHECK(same_bits(a.particles.force, b.particles.force));
  BOOST_REQUIRE_EQUAL(a.clumps.size(), b.clumps.size());
  for (size_t c = 0; c < a.clumps.size(); ++c) {
    BOOST_CHECK(a.clumps[c].pos == b.clumps[c].pos);
    BOOST_CHECK(a.clumps[c].vel == b.clumps[c].vel);
    BOOST_CHECK(a.clumps[c].omega == b.clumps[c].omega);
    BOOST_CHECK(a.clumps[c].orientation.coeffs() == b.clumps[c].orientation.coeffs());
  }
  for (size_t k = 0; k < a.walls.size(); ++k) {
    BOOST_CHECK(a.walls[k].point == b.walls[k].point);
    BOOST_CHECK(a.walls[k].force == b.walls[k].force);
  }
  BOOST_CHECK(a.box.lo == b.box.lo);
  BOOST_CHECK(a.box.hi == b.box.hi);
}

void one_at_a_time(World& w, uint64_t steps) {
  for (uint64_t s = 0; s < steps; ++s) w.step();
}

}  // namespace

BOOST_AUTO_TEST_CASE(advance_is_step_repeated_to_the_bit_with_walls_a_fixed_sphere_and_clumps_or_none) {
  for (const bool clumps : {true, false})
    for (const double damping : {0.0, 0.3})
      for (const bool rotation : {true, false}) {
        BOOST_TEST_CONTEXT("clumps " << clumps << ", local damping " << damping << ", rotation " << rotation) {
          World stepped = walled_column(damping, rotation, clumps), advanced = walled_column(damping, rotation, clumps),
                in_runs = walled_column(damping, rotation, clumps);
          for (World* w : {&stepped, &advanced, &in_runs}) w->compute_forces();
          one_at_a_time(stepped, 300);
          advanced.advance(300);
          in_runs.advance(1), in_runs.advance(0), in_runs.advance(120), in_runs.advance(179);
          // The scene does something: the lid has moved under its servo, the spheres have pushed apart.
          BOOST_TEST(std::abs(stepped.walls.back().point.z() - 5e-3) > 1e-6);
          const World start = walled_column(damping, rotation, clumps);
          double moved = 0;
          for (size_t p = 0; p < start.particles.size(); ++p)
            moved = std::max(moved, (stepped.particles.pos[p] - start.particles.pos[p]).norm());
          BOOST_TEST(moved > 1e-6);
          BOOST_TEST(stepped.active_contacts() > 100u);
          BOOST_TEST(stepped.neighbor_builds > 4u);
          require_same_state(stepped, advanced);
          require_same_state(stepped, in_runs);
        }
      }
}

BOOST_AUTO_TEST_CASE(a_deforming_periodic_box_the_same_through_advance_and_step) {
  World stepped = periodic_lattice(0.98), advanced = periodic_lattice(0.98);
  const Vec3 rate(20, 0, -30);  // 1/s: over 300 steps of 1 us, +0.6% along x and -0.9% along z
  for (World* w : {&stepped, &advanced}) {
    w->compute_forces();
    w->set_box_deformation(rate);
  }
  BOOST_TEST(stepped.active_contacts() > 200u);
  one_at_a_time(stepped, 300);
  advanced.advance(150), advanced.advance(150);
  require_same_state(stepped, advanced);
  BOOST_TEST(stepped.neighbor_builds > 3u);
  const Vec3 L0 = Vec3::Constant(6 * 0.98e-3), L = stepped.box.length();
  for (int d = 0; d < 3; ++d) BOOST_TEST(std::abs(L[d] / (L0[d] * std::exp(rate[d] * stepped.time)) - 1) < 1e-12);
  BOOST_TEST(0.5 * (stepped.box.lo + stepped.box.hi).z() == 0.5 * L0.z(), boost::test_tools::tolerance(1e-12));
}

BOOST_AUTO_TEST_CASE(particles_touching_nothing_keep_their_fractional_coordinates) {
  World w = periodic_lattice(2.0);  // spheres of 1.02 mm on a 2 mm lattice: no contacts, at rest
  const PeriodicBox before = w.box;
  const std::vector<Vec3> pos0 = w.particles.pos;
  w.compute_forces();
  BOOST_REQUIRE_EQUAL(w.active_contacts(), 0u);
  w.set_box_deformation(Vec3(-50, 10, 100));
  w.advance(400);
  BOOST_TEST(std::abs(w.box.length().z() / before.length().z() - std::exp(100 * w.time)) < 1e-12);
  double worst = 0;
  for (size_t p = 0; p < pos0.size(); ++p)
    for (int d = 0; d < 3; ++d) {
      const double f0 = (pos0[p][d] - before.lo[d]) / before.length()[d];
      const double f = (w.particles.pos[p][d] - w.box.lo[d]) / w.box.length()[d];
      worst = std::max(worst, std::abs(f - f0));
    }
  BOOST_TEST(worst < 1e-12);
  BOOST_TEST(w.box.length().z() > 1.03 * before.length().z());  // it did deform (+4%)
}

BOOST_AUTO_TEST_CASE(the_virial_from_the_last_forces_equals_the_one_from_their_positions) {
  World w = periodic_lattice(0.98);
  w.compute_forces();
  const auto& P = w.particles;
  const auto& C = w.pairs;
  const Vec3 L = w.box.length();
  Mat3 contacts = Mat3::Zero();
  size_t active = 0;
  for (size_t k = 0; k < C.size(); ++k) {
    if (!(C.flags[k] & kActive) || C.j[k] < 0) continue;
    const int32_t i = C.i[k], j = C.j[k];
    const Vec3 d = P.pos[size_t(j)] - P.pos[size_t(i)] + Vec3(C.image[0][k] * L[0], C.image[1][k] * L[1],
                                                              C.image[2][k] * L[2]);
    contacts += (C.fn[k] * C.normal[k] - C.fs[k]) * d.transpose();
    ++active;
  }
  BOOST_REQUIRE(active > 200u);
  Mat3 kinetic = Mat3::Zero();
  for (size_t p = 0; p < P.size(); ++p) kinetic += P.mass[p] * P.vel[p] * P.vel[p].transpose();
  const Mat3 expected = contacts + kinetic;
  BOOST_TEST((w.virial_stress(1.0) - expected).norm() / expected.norm() < 1e-12);
}

BOOST_AUTO_TEST_CASE(deforming_a_world_without_a_periodic_box_is_refused) {
  World w;
  BOOST_CHECK_THROW(w.set_box_deformation(Vec3(0, 0, 1)), Error);
  BOOST_CHECK_NO_THROW(w.set_box_deformation(Vec3::Zero()));
  World p = periodic_lattice(2.0);
  BOOST_CHECK_THROW(p.set_box_deformation(Vec3(0, std::nan(""), 0)), Error);
}
