// The contact laws' call on arrays (ABI 1.2's compute_lanes) against their call on one input struct (compute):
//  - `linear`'s compute_lanes gives compute's forces and histories to the bit, for random contacts that reach every
//    branch of compute (an unbonded contact apart, pushing, or pulled by its damping with and without
//    limit_damping; bonded contacts that slip, and bonds that never slip; slip and no slip; no shear spring nor
//    damping), with one parameter set for the whole call and with each contact's own, for calls of 1 to 200
//    contacts and a history stride larger than the count;
//  - a World whose laws all take the lanes call runs the force loop's lanes path (the relative motion and the
//    histories in lanes), and gives the run of the struct path: a bonded block of spinning spheres compressed
//    between two walls (walls' contacts made on the way, some spheres fast-spinning), to round-off (the
//    lanes' relative motion is vectorised, where fused multiply-adds may round differently), on one and two threads;
//  - a twist beyond the cos/sin series' range (0.5 rad in a step) turns the shear history as the struct path does.
#define BOOST_TEST_MODULE law_lanes
#include <boost/test/unit_test.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/world.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

using namespace creepdem;
namespace tt = boost::test_tools;

namespace {

const LoadedPlugin& linear_plugin() {
  static const LoadedPlugin p = load_plugin_file(CREEPDEM_PLUGIN_DIR "/libcreepdem_linear.so");
  return p;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Parameter sets in schema order: k_n, k_s, friction, gamma_n, gamma_t, limit_damping, bonded_friction.
std::vector<std::vector<double>> parameter_sets(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::vector<double>> sets;
  for (int s = 0; s < 12; ++s) {
    const double kn = 1e3 * std::pow(10.0, 3 * u(rng));
    // s % 6 == 4: shear damping without a spring; s % 6 == 5: no shear force at all
    const double ks = s % 6 >= 4 ? 0.0 : kn * (0.2 + u(rng));
    const double gt = s % 6 == 5 ? 0.0 : (s % 6 == 4 ? 5e4 * (0.5 + u(rng)) : (s % 3 == 0 ? 0.0 : 5e3 * u(rng)));
    sets.push_back({kn, ks, s % 4 == 0 ? 0.05 : 0.5, s % 2 ? 0.0 : 8e3 * u(rng), gt, double(s % 2),
                    double((s / 2) % 2)});
  }
  return sets;
}

struct Contacts {
  std::vector<creepdem_contact_input> in;
  std::vector<std::vector<double>> history;  // shear x, y, z, overlap0
  std::vector<uint32_t> set;
};

// Random contacts: overlaps of either sign, approach and shear rates that make dampers pull and contacts slip.
Contacts random_contacts(std::mt19937& rng, size_t n, size_t sets) {
  std::uniform_real_distribution<double> u(-1, 1);
  Contacts c;
  for (size_t e = 0; e < n; ++e) {
    creepdem_contact_input in{};
    in.dt = 1e-6;
    in.overlap = 1e-5 * u(rng);
    in.overlap_rate = 0.5 * u(rng);
    const Vec3 n3 = Vec3(u(rng), u(rng), u(rng)).normalized();
    in.normal[0] = n3.x(), in.normal[1] = n3.y(), in.normal[2] = n3.z();
    Vec3 v(u(rng), u(rng), u(rng));
    v = (e % 5 == 0 ? 0.0 : 0.3) * (v - v.dot(n3) * n3);  // every fifth without shear motion
    in.shear_velocity[0] = v.x(), in.shear_velocity[1] = v.y(), in.shear_velocity[2] = v.z();
    in.radius_i = 5e-4, in.radius_j = e % 7 == 0 ? 0.0 : 4e-4;
    in.mass_eff = 1e-4 * (1.5 + u(rng));
    in.bonded = e % 3 == 0 ? 1 : 0;
    c.in.push_back(in);
    Vec3 s(u(rng), u(rng), u(rng));
    s = (e % 4 == 0 ? 0.0 : 2e-6) * (s - s.dot(n3) * n3);
    c.history.push_back({s.x(), s.y(), s.z(), in.bonded ? 5e-6 * u(rng) : 0.0});
    c.set.push_back(uint32_t(std::uniform_int_distribution<size_t>(0, sets - 1)(rng)));
  }
  return c;
}

// What compute gave, and which of its branches the contacts took.
struct Reference {
  std::vector<creepdem_contact_output> out;
  std::vector<std::vector<double>> history;
  int apart = 0, pulled = 0, slipped = 0, held_bonds = 0, shearless = 0;
};

Reference by_compute(const Contacts& c, const std::vector<std::vector<double>>& sets, bool one_set) {
  const creepdem_contact_vtable& law = *linear_plugin().info().contact;
  Reference r;
  r.history = c.history;
  for (size_t e = 0; e < c.in.size(); ++e) {
    const std::vector<double>& p = sets[one_set ? 0 : c.set[e]];
    creepdem_contact_output out{};
    law.compute(p.data(), &c.in[e], r.history[e].data(), &out);
    r.out.push_back(out);
    const creepdem_contact_input& in = c.in[e];
    const double elastic = p[0] * (in.overlap - c.history[e][3]);
    const double total = elastic + p[3] * in.mass_eff * in.overlap_rate;
    if (!in.bonded && elastic <= 0) ++r.apart;
    if (!in.bonded && elastic > 0 && total < 0) ++r.pulled;
    if (p[1] == 0 && p[4] == 0) ++r.shearless;
    // Slip: the law's shear force is the Coulomb limit, below the spring's.
    const double spring_force = std::hypot(p[1] * (c.history[e][0] + in.shear_velocity[0] * in.dt),
                                           p[1] * (c.history[e][1] + in.shear_velocity[1] * in.dt),
                                           p[1] * (c.history[e][2] + in.shear_velocity[2] * in.dt));
    const double shear = std::hypot(out.shear_force[0], out.shear_force[1], out.shear_force[2]);
    if (p[4] == 0 && shear < 0.999 * spring_force) ++r.slipped;
    if (in.bonded && p[6] == 0 && spring_force > p[2] * std::abs(out.normal_force)) ++r.held_bonds;
  }
  return r;
}

// The same contacts through compute_lanes, histories laid out with `stride` >= count.
void check_lanes(const Contacts& c, const std::vector<std::vector<double>>& sets, bool one_set, size_t stride) {
  const size_t n = c.in.size();
  std::vector<double> table;
  for (const auto& p : sets) table.insert(table.end(), p.begin(), p.end());
  std::vector<double> f[17];
  for (auto& a : f) a.assign(n, 0.0);
  enum { ov, rate, nx, ny, nz, svx, svy, svz, ri, rj, meff, bonded, fn, fx, fy, fz };
  for (size_t e = 0; e < n; ++e) {
    const creepdem_contact_input& in = c.in[e];
    f[ov][e] = in.overlap, f[rate][e] = in.overlap_rate;
    f[nx][e] = in.normal[0], f[ny][e] = in.normal[1], f[nz][e] = in.normal[2];
    f[svx][e] = in.shear_velocity[0], f[svy][e] = in.shear_velocity[1], f[svz][e] = in.shear_velocity[2];
    f[ri][e] = in.radius_i, f[rj][e] = in.radius_j, f[meff][e] = in.mass_eff, f[bonded][e] = in.bonded;
    f[fn][e] = f[fx][e] = f[fy][e] = f[fz][e] = 0.0;
  }
  std::vector<double> history(4 * stride, -7.0);  // lanes beyond the count stay as they are
  for (size_t e = 0; e < n; ++e)
    for (size_t s = 0; s < 4; ++s) history[s * stride + e] = c.history[e][s];
  std::vector<uint32_t> index = c.set;
  if (one_set) std::fill(index.begin(), index.end(), 0u);
  std::vector<int> status(n, 0);
  creepdem_contact_lanes l{};
  l.count = int(n), l.dt = c.in[0].dt;
  l.param_table = table.data(), l.param_index = index.data(), l.param_count = int(sets[0].size());
  l.shared_params = one_set ? table.data() : nullptr;
  l.overlap = f[ov].data(), l.overlap_rate = f[rate].data();
  l.normal_x = f[nx].data(), l.normal_y = f[ny].data(), l.normal_z = f[nz].data();
  l.shear_velocity_x = f[svx].data(), l.shear_velocity_y = f[svy].data(), l.shear_velocity_z = f[svz].data();
  l.radius_i = f[ri].data(), l.radius_j = f[rj].data(), l.mass_eff = f[meff].data(), l.bonded = f[bonded].data();
  l.history = history.data(), l.history_stride = int(stride);
  l.normal_force = f[fn].data(), l.shear_force_x = f[fx].data(), l.shear_force_y = f[fy].data();
  l.shear_force_z = f[fz].data(), l.status = status.data();
  linear_plugin().info().contact->compute_lanes(&l);

  const Reference r = by_compute(c, sets, one_set);
  size_t differ = 0;
  for (size_t e = 0; e < n; ++e) {
    bool same = same_bits(f[fn][e], r.out[e].normal_force) && same_bits(f[fx][e], r.out[e].shear_force[0]) &&
                same_bits(f[fy][e], r.out[e].shear_force[1]) && same_bits(f[fz][e], r.out[e].shear_force[2]) &&
                status[e] == r.out[e].status;
    for (size_t s = 0; s < 4; ++s) same = same && same_bits(history[s * stride + e], r.history[e][s]);
    differ += same ? 0 : 1;
  }
  BOOST_TEST(differ == 0u, differ << " of " << n << " contacts differ (" << (one_set ? "one set" : "own sets")
                                  << ", stride " << stride << ")");
  for (size_t e = n; e < stride; ++e) BOOST_TEST(history[e] == -7.0);
  if (n == 200 && !one_set) {  // the random contacts reach every branch of compute
    BOOST_TEST(r.apart > 0);
    BOOST_TEST(r.pulled > 0);
    BOOST_TEST(r.slipped > 0);
    BOOST_TEST(r.held_bonds > 0);
    BOOST_TEST(r.shearless > 0);
  }
}

}  // namespace

BOOST_AUTO_TEST_CASE(linear_lanes_give_compute_bits) {
  BOOST_REQUIRE(linear_plugin().info().abi_minor >= 2);
  BOOST_REQUIRE(linear_plugin().info().contact->compute_lanes != nullptr);
  std::mt19937 rng(21);
  const auto sets = parameter_sets(rng);
  for (size_t n : {size_t(1), size_t(3), size_t(64), size_t(65), size_t(200)}) {
    const Contacts c = random_contacts(rng, n, sets.size());
    check_lanes(c, sets, false, n);
    check_lanes(c, sets, false, n + 5);
    check_lanes(c, sets, true, n);
  }
  // One set without shear spring nor damping for the whole call (its own path in the plugin).
  const std::vector<std::vector<double>> shearless = {{2e4, 0.0, 0.5, 1e3, 0.0, 1.0, 1.0}};
  check_lanes(random_contacts(rng, 100, 1), shearless, true, 100);
}

namespace {

struct BlockRun {
  std::vector<Vec3> pos, omega;
  double lid_force = 0;
  size_t contacts = 0;
  bool lanes = false;
};

// A 5 x 5 x 6 block of bonded spheres on a floor, a lid coming down on it, every sphere spinning (every 17th fast),
// 300 steps.
BlockRun compressed_block(bool lanes, int threads) {
  omp_set_num_threads(threads);
  World w;
  const auto params = resolve_params(linear_plugin().info(),
                                     {{"k_n", {2e4, {}}}, {"k_s", {8e3, {}}}, {"friction", {0.3, {}}},
                                      {"gamma_n", {2e3, {}}}, {"gamma_t", {500, {}}}},
                                     "test");
  const int model = w.add_model(&linear_plugin().info(), params.numbers);
  if (!lanes) w.models[size_t(model)].compute_lanes = nullptr;
  w.assign(kMortar, kMortar, model);
  w.assign_wall(kMortar, model);
  const double r = 0.5e-3, a = 0.98e-3;
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int z = 0; z < 6; ++z)
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 5; ++x) {
        const int p = w.particles.add_sphere(Vec3(a * x + 0.02e-3 * u(rng), a * y, r + 0.001e-3 + a * z), r, 2500,
                                             kMortar);
        const double spin = p % 17 == 0 ? 4e4 : 300;  // a twist of 0.004 rad a step for the fast ones
        w.particles.omega[size_t(p)] = spin * Vec3(u(rng), u(rng), u(rng));
      }
  Wall floor, lid;
  floor.name = "floor", floor.point = Vec3::Zero(), floor.normal = Vec3::UnitZ();
  lid.name = "lid", lid.point = Vec3(0, 0, 5 * a + 2 * r + 0.01e-3), lid.normal = -Vec3::UnitZ();
  lid.velocity = Vec3(0, 0, -0.2);
  w.walls.push_back(floor), w.walls.push_back(lid);
  w.settings.dt = 2e-7;
  w.settings.skin = 0.05e-3;
  w.settings.rotation = true;
  w.min_work_per_thread = 0;
  BOOST_TEST(w.bond_current_contacts() > 300u);
  w.run(300);
  BlockRun b{w.particles.pos, w.particles.omega, w.walls[1].force.z(), 0, w.lanes_force_loop()};
  for (size_t k = 0; k < w.pairs.size(); ++k) b.contacts += (w.pairs.flags[k] & kActive) ? 1 : 0;
  return b;
}

}  // namespace

BOOST_AUTO_TEST_CASE(the_lanes_path_gives_the_struct_paths_run) {
  for (int threads : {1, 2}) {
    const BlockRun lanes = compressed_block(true, threads), structs = compressed_block(false, threads);
    BOOST_TEST(lanes.lanes);
    BOOST_TEST(!structs.lanes);
    BOOST_TEST(lanes.contacts == structs.contacts);
    BOOST_TEST(lanes.lid_force > 0.0);  // the lid has reached the block
    BOOST_TEST(lanes.lid_force == structs.lid_force, tt::tolerance(1e-9));
    double worst = 0, worst_spin = 0, spin = 0;
    for (size_t p = 0; p < lanes.pos.size(); ++p) {
      worst = std::max(worst, (lanes.pos[p] - structs.pos[p]).norm());
      worst_spin = std::max(worst_spin, (lanes.omega[p] - structs.omega[p]).norm());
      spin = std::max(spin, lanes.omega[p].norm());
    }
    const double moved = 0.2 * 300 * 2e-7;  // how far the lid went
    BOOST_TEST(worst < 1e-9 * moved);
    BOOST_TEST(worst_spin < 1e-9 * spin);
  }
}

namespace {

// Two bonded spheres sheared for 10 steps, then spun about their contact normal so fast that the twist of a step
// (0.5 rad) is far beyond the cos/sin series' range: the shear history after 3 more steps.
std::vector<double> twisted_pair(bool lanes) {
  omp_set_num_threads(1);
  World w;
  const auto params = resolve_params(linear_plugin().info(), {{"k_n", {2e4, {}}}, {"k_s", {8e3, {}}}}, "test");
  const int model = w.add_model(&linear_plugin().info(), params.numbers);
  if (!lanes) w.models[size_t(model)].compute_lanes = nullptr;
  w.assign(kMortar, kMortar, model);
  const double r = 0.5e-3;
  w.particles.add_sphere(Vec3::Zero(), r, 2500, kMortar);
  w.particles.add_sphere(Vec3(2 * r - 1e-6, 0, 0), r, 2500, kMortar);
  w.settings.dt = 2e-7;
  w.settings.rotation = true;
  BOOST_TEST(w.bond_current_contacts() == 1u);
  w.particles.vel[1] = Vec3(0, 0.05, 0.02);
  w.run(10);
  w.particles.omega[0] = w.particles.omega[1] = Vec3(2.5e6, 0, 0);  // twist 0.5 * (w0 + w1) . n dt = 0.5
  w.run(3);
  return w.pairs.history;
}

}  // namespace

BOOST_AUTO_TEST_CASE(a_twist_beyond_the_series_takes_cos_and_sin) {
  const std::vector<double> lanes = twisted_pair(true), structs = twisted_pair(false);
  BOOST_REQUIRE(lanes.size() == structs.size());
  BOOST_REQUIRE(lanes.size() >= 3u);
  const double shear = std::hypot(structs[0], structs[1], structs[2]);
  BOOST_TEST(shear > 0.0);
  for (size_t s = 0; s < 3; ++s) BOOST_TEST(std::abs(lanes[s] - structs[s]) <= 1e-13 * shear);
}
