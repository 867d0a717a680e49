// Rigid clumps: mass properties of overlapping spheres against an independent 1-D reference, free
// rigid-body rotation (energy and angular momentum), and a clump coming to rest on a wall.
#define BOOST_TEST_MODULE clumps
#include <boost/test/unit_test.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/world.hpp>

#include <omp.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

using namespace creepdem;

namespace {

constexpr double kDensity = 2700;  // kg/m^3, an aggregate

// A handful of particles: one thread. With OpenMP threads, the start-up and barriers of every parallel
// loop dominate, and on a loaded machine make the suite 40x slower.
struct SingleThread {
  SingleThread() { omp_set_num_threads(1); }
};
BOOST_TEST_GLOBAL_FIXTURE(SingleThread);

// ---------------------------------------------------------------------------------------------------
// Reference: the union of two spheres on the z axis (centre 1 at z = 0 with radius r1, centre 2 at z = d
// with radius r2) is a solid of revolution. Its cross-section at height z is the larger of the two discs,
// rho(z)^2 = max(r1^2 - z^2, r2^2 - (z - d)^2, 0), so (per unit density)
//   V = pi int rho^2 dz,  V z_c = pi int rho^2 z dz,
//   I_axial = (pi/2) int rho^4 dz                      (a disc: m rho^2 / 2),
//   I_transverse(0) = int (pi rho^4 / 4 + pi rho^2 z^2) dz  (a disc about its diameter, plus parallel axis),
// and I_transverse about the centre of mass = I_transverse(0) - V z_c^2. Between the breakpoints (the
// sphere ends +-r1, d +- r2, and the plane z* where the two discs are equal) each integrand is one
// polynomial of degree <= 4, so a composite Simpson rule on each piece converges to round-off.
struct AxisymmetricReference {
  double volume = 0, zc = 0, i_axial = 0, i_transverse = 0;  // per unit density, about the centre
};

double section2(double z, double r1, double r2, double d) {
  return std::max({r1 * r1 - z * z, r2 * r2 - (z - d) * (z - d), 0.0});
}

AxisymmetricReference two_sphere_reference(double r1, double r2, double d) {
  std::vector<double> cuts = {-r1, r1, d - r2, d + r2};
  if (d > 0) cuts.push_back((d * d + r1 * r1 - r2 * r2) / (2 * d));  // rho_1 = rho_2
  const double zlo = std::min(-r1, d - r2), zhi = std::max(r1, d + r2);
  std::vector<double> pts;
  for (double c : cuts) pts.push_back(std::clamp(c, zlo, zhi));
  std::sort(pts.begin(), pts.end());
  double v = 0, m1 = 0, q4 = 0, q2z2 = 0;
  const int n = 2000;  // Simpson intervals per piece (even)
  for (size_t p = 0; p + 1 < pts.size(); ++p) {
    const double a = pts[p], b = pts[p + 1], h = (b - a) / n;
    if (h <= 0) continue;
    for (int k = 0; k <= n; ++k) {
      const double z = a + k * h, w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
      const double s2 = section2(z, r1, r2, d);
      v += w * h / 3 * M_PI * s2;
      m1 += w * h / 3 * M_PI * s2 * z;
      q4 += w * h / 3 * M_PI * s2 * s2;
      q2z2 += w * h / 3 * M_PI * s2 * z * z;
    }
  }
  AxisymmetricReference r;
  r.volume = v;
  r.zc = m1 / v;
  r.i_axial = 0.5 * q4;
  r.i_transverse = 0.25 * q4 + q2z2 - v * r.zc * r.zc;
  return r;
}

double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// The reference itself, against closed forms: disjoint spheres (sum of spheres with parallel axes) and
// the lens of two equal overlapping spheres, V_lens = pi (4r + d)(2r - d)^2 / 12.
BOOST_AUTO_TEST_CASE(reference_matches_closed_forms) {
  const double r1 = 5e-3, r2 = 3e-3, d = 9e-3;
  const auto far = two_sphere_reference(r1, r2, d);
  const double v1 = sphere_volume(r1), v2 = sphere_volume(r2), zc = v2 * d / (v1 + v2);
  BOOST_TEST(far.volume == v1 + v2, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(far.zc == zc, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(far.i_axial == 0.4 * (v1 * r1 * r1 + v2 * r2 * r2), boost::test_tools::tolerance(1e-9));
  BOOST_TEST(far.i_transverse == 0.4 * (v1 * r1 * r1 + v2 * r2 * r2) + v1 * zc * zc + v2 * (d - zc) * (d - zc),
             boost::test_tools::tolerance(1e-9));
  const double r = 5e-3, dd = 1.5 * r;
  const auto lens = two_sphere_reference(r, r, dd);
  const double v_lens = M_PI * (4 * r + dd) * (2 * r - dd) * (2 * r - dd) / 12;
  BOOST_TEST(lens.volume == 2 * sphere_volume(r) - v_lens, boost::test_tools::tolerance(1e-9));
  BOOST_TEST(lens.zc == dd / 2, boost::test_tools::tolerance(1e-9));
}

// A two-sphere clump along a tilted axis u (so nothing is aligned with the integration grid):
// the reference tensor is I_t (1 - u u^T) + I_a u u^T about the centre c1 + z_c u.
struct TwoSphereCase {
  double r1, r2, d;
};
const TwoSphereCase kCases[] = {
    {5e-3, 5e-3, 1.5 * 5e-3},        // equal radii, overlap half a radius
    {5e-3, 3e-3, 8e-3 - 0.5 * 3e-3},  // unequal, overlap half the small radius
    {5e-3, 3e-3, 3e-3},               // the small sphere mostly inside the large one
};
const Vec3 kAxis = Vec3(1, 2, 3).normalized();
const Vec3 kFirstCentre(0.12, -0.05, 0.31);  // far from the origin on purpose

void check_mass_properties(const TwoSphereCase& cs, int cells, double tol, double* worst) {
  const auto ref = two_sphere_reference(cs.r1, cs.r2, cs.d);
  const Vec3 c2 = kFirstCentre + cs.d * kAxis;
  const auto mp = union_mass_properties({kFirstCentre, c2}, {cs.r1, cs.r2}, kDensity, cells);
  const Mat3 uu = kAxis * kAxis.transpose();
  const Mat3 i_ref = kDensity * (ref.i_transverse * (Mat3::Identity() - uu) + ref.i_axial * uu);
  const Vec3 centre_ref = kFirstCentre + ref.zc * kAxis;
  const double e_mass = std::abs(mp.mass / (kDensity * ref.volume) - 1);
  const double e_centre = (mp.centre - centre_ref).norm() / cs.r1;  // relative to the clump size
  const double e_inertia = (mp.inertia - i_ref).norm() / i_ref.norm();
  BOOST_TEST_MESSAGE("r1 " << cs.r1 << " r2 " << cs.r2 << " d " << cs.d << " cells " << cells << ": mass "
                           << e_mass << ", centre " << e_centre << " r1, inertia " << e_inertia);
  BOOST_TEST(e_mass < tol);
  BOOST_TEST(e_centre < tol);
  BOOST_TEST(e_inertia < tol);
  *worst = std::max({*worst, e_mass, e_centre, e_inertia});
}

BOOST_AUTO_TEST_CASE(two_sphere_union_matches_reference) {
  double worst_coarse = 0, worst_default = 0;
  for (const auto& cs : kCases) {
    check_mass_properties(cs, 32, 1e-2, &worst_coarse);  // 1% at a coarse grid
    check_mass_properties(cs, 96, 2e-3, &worst_default);  // the add_clump default
  }
  BOOST_TEST_MESSAGE("worst relative error: " << worst_coarse << " (32 cells), " << worst_default << " (96 cells)");
}

// add_clump puts the body at the centre of mass with the principal moments of the reference.
BOOST_AUTO_TEST_CASE(add_clump_uses_union_properties) {
  const auto& cs = kCases[1];
  const auto ref = two_sphere_reference(cs.r1, cs.r2, cs.d);
  World w;
  const int a = w.particles.add_sphere(kFirstCentre, cs.r1, kDensity, kAggregate);
  const int b = w.particles.add_sphere(kFirstCentre + cs.d * kAxis, cs.r2, kDensity, kAggregate);
  const int id = w.add_clump({a, b}, kDensity);
  const Clump& c = w.clumps[id];
  BOOST_TEST(c.mass == kDensity * ref.volume, boost::test_tools::tolerance(2e-3));
  BOOST_TEST((c.pos - (kFirstCentre + ref.zc * kAxis)).norm() < 2e-3 * cs.r1);
  std::vector<double> got(c.inertia_principal.data(), c.inertia_principal.data() + 3);
  std::vector<double> want = {kDensity * ref.i_transverse, kDensity * ref.i_transverse, kDensity * ref.i_axial};
  std::sort(got.begin(), got.end()), std::sort(want.begin(), want.end());
  for (int k = 0; k < 3; ++k) BOOST_TEST(got[k] == want[k], boost::test_tools::tolerance(2e-3));
  // Members stay where they were: the body frame reproduces their positions.
  BOOST_TEST((w.particles.pos[b] - (kFirstCentre + cs.d * kAxis)).norm() < 1e-12);
  double msum = w.particles.mass[a] + w.particles.mass[b];
  BOOST_TEST(msum == c.mass, boost::test_tools::tolerance(1e-12));
}

// ---------------------------------------------------------------------------------------------------
// Free rigid-body rotation: an asymmetric three-sphere clump, no contacts, no gravity, spinning about a
// non-principal axis, so it tumbles (omega changes direction) while its kinetic energy and world-frame
// angular momentum must stay constant.
Vec3 spin_momentum(const Clump& c) {
  const Mat3 R = c.orientation.toRotationMatrix();
  return R * c.inertia_principal.asDiagonal() * (R.transpose() * c.omega);
}

BOOST_AUTO_TEST_CASE(free_clump_conserves_energy_and_angular_momentum) {
  World w;
  const int a = w.particles.add_sphere({0, 0, 0}, 5e-3, kDensity, kAggregate);
  const int b = w.particles.add_sphere({7e-3, 0, 0}, 4e-3, kDensity, kAggregate);
  const int c = w.particles.add_sphere({2e-3, 6e-3, 1e-3}, 3e-3, kDensity, kAggregate);
  const int id = w.add_clump({a, b, c}, kDensity, 48);
  const Vec3 I = w.clumps[id].inertia_principal;
  BOOST_TEST_REQUIRE(std::abs(I[0] - I[1]) > 0.05 * I[2]);  // an asymmetric top
  BOOST_TEST_REQUIRE(std::abs(I[1] - I[2]) > 0.05 * I[2]);
  w.clumps[id].omega = Vec3(30, -20, 45);  // rad/s, world frame, not along a principal axis
  w.clumps[id].vel = Vec3(0.01, 0, -0.02);
  w.settings.dt = 5e-5;  // |omega| dt = 3e-3 rad
  const Vec3 x0 = w.clumps[id].pos, v0 = w.clumps[id].vel, w0 = w.clumps[id].omega;
  const double e0 = w.kinetic_energy();
  const Vec3 l0 = spin_momentum(w.clumps[id]);
  const double d_ab = (w.particles.pos[b] - w.particles.pos[a]).norm();
  double e_drift = 0, l_drift = 0, tumble = 0;
  const int chunks = 200, per_chunk = 100;  // 20000 steps, 1 s, about 9 turns
  for (int k = 0; k < chunks; ++k) {
    w.run(per_chunk);
    const Clump& cl = w.clumps[id];
    e_drift = std::max(e_drift, std::abs(w.kinetic_energy() / e0 - 1));
    l_drift = std::max(l_drift, (spin_momentum(cl) - l0).norm() / l0.norm());
    tumble = std::max(tumble, std::acos(std::clamp(cl.omega.normalized().dot(w0.normalized()), -1.0, 1.0)));
  }
  BOOST_TEST_MESSAGE("free clump over 20000 steps: max |dE/E| " << e_drift << ", max |dL|/|L| " << l_drift
                                                                << ", omega turned up to " << tumble << " rad");
  BOOST_TEST(tumble > 0.2);  // it really tumbles: omega is not conserved, only L is
  BOOST_TEST(e_drift < 1e-3);
  BOOST_TEST(l_drift < 1e-3);
  // Translation is free flight, and the members stay rigidly attached.
  BOOST_TEST((w.clumps[id].pos - (x0 + w.time * v0)).norm() < 1e-9);
  BOOST_TEST((w.particles.pos[b] - w.particles.pos[a]).norm() == d_ab, boost::test_tools::tolerance(1e-9));
}

// ---------------------------------------------------------------------------------------------------
// A two-sphere clump (unequal radii, frictionless linear contacts) dropped tilted onto a floor comes to
// rest on both spheres. Statics: the floor carries the weight m g, and with the contact points under the
// sphere centres the moment balance about the centre of mass splits it as F_small / (m g) = s / d, with s
// the distance of the centre of mass from the large sphere's centre. (A gravity that acted at the
// members' mean position instead of the centre of mass would give F_small = m g / 2.)
BOOST_AUTO_TEST_CASE(clump_comes_to_rest_on_wall) {
  const auto plugin = load_plugin_file(CREEPDEM_PLUGIN_DIR "/libcreepdem_linear.so");
  const double r1 = 5e-3, r2 = 3e-3, d = 6.5e-3, kn = 1e5;
  const auto ref = two_sphere_reference(r1, r2, d);
  const double m_ref = kDensity * ref.volume;
  const double gamma_n = 0.3 * 2 * std::sqrt(kn / m_ref);  // 30% of critical damping of one contact
  const auto params = resolve_params(plugin.info(), {{"k_n", {kn, {}}}, {"gamma_n", {gamma_n, {}}}}, "test");
  World w;
  const int model = w.add_model(&plugin.info(), params.numbers);
  w.assign_wall(kAggregate, model);
  Wall floor;
  floor.name = "floor";
  w.walls.push_back(floor);
  // Tilted by 35 degrees (the resting tilt is asin((r1 - r2) / d) = 17.9 degrees), large sphere lowest and
  // 0.5 mm above the floor.
  const double tilt = 35 * M_PI / 180;
  const Vec3 c1(0.01, 0.02, r1 + 0.5e-3), u(std::cos(tilt), 0, std::sin(tilt));
  const int a = w.particles.add_sphere(c1, r1, kDensity, kAggregate);
  const int b = w.particles.add_sphere(c1 + d * u, r2, kDensity, kAggregate);
  const int id = w.add_clump({a, b}, kDensity);
  const double m = w.clumps[id].mass;
  w.settings.gravity = Vec3(0, 0, -9.81);
  w.settings.local_damping = 0.1;
  w.settings.dt = 0.1 * std::sqrt(m / kn);
  double ke = 0;
  for (int k = 0; k < 60 && (k < 5 || ke > 1e-8 * m * 9.81 * r1); ++k) {
    w.run(2000);
    ke = w.kinetic_energy();
  }
  BOOST_TEST_MESSAGE("clump on floor after " << w.step_count << " steps (" << w.time << " s): KE " << ke << " J");
  BOOST_TEST(ke < 1e-8 * m * 9.81 * r1);  // at rest: KE a 1e-8 part of the drop's energy scale
  const double weight = m * 9.81;
  BOOST_TEST(-w.walls[0].force.z() == weight, boost::test_tools::tolerance(1e-2));
  BOOST_TEST(w.walls[0].force.head<2>().norm() < 1e-6 * weight);
  // Both spheres touch; the split follows the moment balance about the centre of mass.
  double f_large = 0, f_small = 0;
  for (size_t k = 0; k < w.pairs.size(); ++k) {
    if (!(w.pairs.flags[k] & kActive) || w.pairs.j[k] >= 0) continue;
    (w.pairs.i[k] == a ? f_large : f_small) += w.pairs.fn[k];
  }
  BOOST_TEST_MESSAGE("floor force " << -w.walls[0].force.z() << " N vs m g " << weight << " N; small sphere carries "
                                    << f_small / weight << " of it, statics " << ref.zc / d);
  BOOST_TEST(f_small / weight == ref.zc / d, boost::test_tools::tolerance(1e-2));
  BOOST_TEST(f_large / weight == 1 - ref.zc / d, boost::test_tools::tolerance(1e-2));
  // Resting tilt: centres at heights r1 and r2, so the axis from large to small drops by r1 - r2 over d.
  const Vec3 axis = (w.particles.pos[b] - w.particles.pos[a]).normalized();
  BOOST_TEST(-std::asin(axis.z()) == std::asin((r1 - r2) / d), boost::test_tools::tolerance(1e-3));
}

}  // namespace
