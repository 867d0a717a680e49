// The stages that build the digital specimen (gradation, clumps, mortar_fill, air_voids), driven through
// StageHost as the runner would (each stage reseeded from the run seed and its index), at quick fidelity
// (4 mm mortar spheres).
// The coarse aggregates are checked in the real 40 x 40 x 80 mm box (about 10800 clumps). The mortar stages
// are checked in a 16 x 16 x 32 mm box (the smallest four 4 mm spheres wide): packing the full box takes
// minutes with today's engine (see the mortar_fill header), too long for a unit test; the box size does not
// enter what is checked (porosity, floats, air voids, the gradation by mass, determinism).
#define BOOST_TEST_MODULE stage_specimen
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <creepdem/stage_host.hpp>

#include "../plugins/stage_clumps/clump_shape.hpp"
#include "../plugins/stage_gradation/coarse_sizes.hpp"
#include "../plugins/stage_gradation/gradation_check.hpp"
#include "../plugins/stage_gradation/sieve_table.hpp"

#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace creepdem;
namespace tt = boost::test_tools;

namespace {

const PluginRegistry& registry() {
  static PluginRegistry reg(std::vector<std::filesystem::path>{CREEPDEM_PLUGIN_DIR});
  return reg;
}

ParamValue num(double v) { return ParamValue{v, std::nullopt}; }
ParamValue text(const std::string& v) { return ParamValue{std::nullopt, v}; }

// One run: stages in order, each reseeded the way the runner does it.
struct Run {
  uint64_t seed;
  StageHost host;
  size_t index = 0;
  explicit Run(uint64_t s) : seed(s), host(registry(), s, 40.0, std::filesystem::temp_directory_path()) {}
  void stage(const std::string& name, const ParamMap& given = {}) {
    host.reseed(seed * 1000003ULL + index++ * 7919ULL + 1);
    const auto& p = registry().get(name, CREEPDEM_KIND_STAGE);
    host.run_stage(p, resolve_params(p.info(), given, "test"), "test");
  }
  double result(const std::string& key) const {
    for (const auto& [k, v] : host.results)
      if (k == key) return std::get<double>(v);
    BOOST_FAIL("no result " + key);
    return 0;
  }
};

double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

// Solid volume of the specimen: clump masses / aggregate density + free sphere volumes.
double solid_volume(const World& w, double rho_aggregate) {
  double v = 0;
  for (const auto& c : w.clumps) v += c.mass / rho_aggregate;
  for (size_t p = 0; p < w.particles.size(); ++p)
    if (w.particles.clump[p] < 0) v += sphere_volume(w.particles.radius[p]);
  return v;
}

// Largest overlap between member spheres of different clumps (brute force over a cell grid).
double max_clump_overlap(const World& w) {
  const auto& P = w.particles;
  double rmax = 0;
  for (size_t p = 0; p < P.size(); ++p) rmax = std::max(rmax, P.radius[p]);
  const double cell = 2 * rmax;
  std::map<std::array<int, 3>, std::vector<size_t>> grid;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.clump[p] >= 0)
      grid[{int(P.pos[p].x() / cell), int(P.pos[p].y() / cell), int(P.pos[p].z() / cell)}].push_back(p);
  double worst = -1e300;
  for (const auto& [key, members] : grid)
    for (size_t p : members)
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = grid.find({key[0] + dx, key[1] + dy, key[2] + dz});
            if (it == grid.end()) continue;
            for (size_t q : it->second)
              if (q > p && P.clump[q] != P.clump[p])
                worst = std::max(worst, P.radius[p] + P.radius[q] - (P.pos[p] - P.pos[q]).norm());
          }
  return worst;
}

// The coarse aggregates of the quick-fidelity specimen in the full box, built once.
struct FullBoxClumps {
  std::unique_ptr<Run> run;
  std::vector<double> coarse_diameters, clump_diameters, densities, box;  // clump_diameters: in engine order
  double clump_overlap = 0;       // largest overlap between members of different clumps, m
  double outside_box = 0;         // largest distance a member sticks out of the box, m
  double clump_volume_error = 0;  // largest |engine union volume / (pi d^3 / 6) - 1|
};

const FullBoxClumps& full_box() {
  static FullBoxClumps q = [] {
    FullBoxClumps s;
    s.run = std::make_unique<Run>(1);
    Run& r = *s.run;
    const World& w = r.host.world;
    r.stage("gradation", {{"mortar_diameter", num(4e-3)}});
    s.coarse_diameters = r.host.arrays.at("coarse_diameters");
    s.densities = r.host.arrays.at("densities");
    s.box = r.host.arrays.at("box");
    r.stage("clumps");
    s.clump_diameters = r.host.arrays.at("clump_diameters");
    s.clump_overlap = max_clump_overlap(w);
    for (size_t p = 0; p < w.particles.size(); ++p)
      for (int d = 0; d < 3; ++d)
        s.outside_box = std::max({s.outside_box, w.particles.radius[p] - w.particles.pos[p][d],
                                  w.particles.pos[p][d] + w.particles.radius[p] - s.box[d]});
    for (size_t c = 0; c < w.clumps.size() && c < s.clump_diameters.size(); ++c) {
      const double d = s.clump_diameters[c];
      s.clump_volume_error = std::max(
          s.clump_volume_error, std::abs(w.clumps[c].mass / s.densities[0] / (M_PI / 6 * d * d * d) - 1));
    }
    return s;
  }();
  return q;
}

// A whole specimen in the small box, with measurements taken between the stages.
struct SmallSpecimen {
  std::unique_ptr<Run> run;
  double rho_aggregate = 0, box_volume = 0;
  double porosity_after_fill = 0;
  double below_min_contacts = 0;  // fraction of mortar spheres with < 3 contacts after mortar_fill
  double mortar_volume_before_voids = 0, mortar_volume_after_voids = 0;
};

SmallSpecimen build_small(uint64_t seed) {
  SmallSpecimen s;
  s.run = std::make_unique<Run>(seed);
  Run& r = *s.run;
  const World& w = r.host.world;
  r.stage("gradation", {{"mortar_diameter", num(4e-3)}, {"lx", num(0.016)}, {"ly", num(0.016)}, {"lz", num(0.032)}});
  s.rho_aggregate = r.host.arrays.at("densities").at(0);
  s.box_volume = 0.016 * 0.016 * 0.032;
  // The cell order from the first sphere on (by default only from 20,000: this specimen would keep the order of
  // insertion), so that contacting_mortar_spheres_have_close_indices checks it.
  r.stage("clumps", {{"cell_order_from", num(0)}});
  r.stage("mortar_fill", {{"cell_order_from", num(0)}});
  s.porosity_after_fill = 1 - solid_volume(w, s.rho_aggregate) / s.box_volume;
  std::vector<int> contacts(w.particles.size(), 0);
  for (size_t k = 0; k < w.pairs.size(); ++k)
    if (w.pairs.flags[k] & kActive) {
      ++contacts[w.pairs.i[k]];
      if (w.pairs.j[k] >= 0) ++contacts[w.pairs.j[k]];
    }
  size_t mortar = 0, low = 0;
  for (size_t p = 0; p < w.particles.size(); ++p)
    if (w.particles.phase[p] == kMortar) {
      ++mortar, low += contacts[p] < 3;
      s.mortar_volume_before_voids += sphere_volume(w.particles.radius[p]);
    }
  s.below_min_contacts = double(low) / double(mortar);
  r.stage("air_voids");
  for (size_t p = 0; p < w.particles.size(); ++p)
    if (w.particles.phase[p] == kMortar) s.mortar_volume_after_voids += sphere_volume(w.particles.radius[p]);
  return s;
}

const SmallSpecimen& small() {
  static SmallSpecimen s = build_small(7);
  return s;
}

// The built gradation of a run, from the World's clumps and the air voids as built.
std::vector<specimen::GradationPoint> gradation_of(const Run& r, double air_voids) {
  const World& w = r.host.world;
  const auto box = r.host.arrays.at("box");
  specimen::BuiltSpecimen s;
  for (const auto& c : w.clumps) s.clump_masses.push_back(c.mass);
  s.rho_aggregate = r.host.arrays.at("densities").at(0), s.rho_mortar = r.host.arrays.at("densities").at(1);
  s.box_volume = box[0] * box[1] * box[2];
  s.air_voids = air_voids;
  s.fine_fraction_of_mortar = r.host.arrays.at("mortar_fine_fraction").at(0);
  return specimen::built_gradation(s, {2.36e-3, 1.18e-3});
}

}  // namespace

BOOST_AUTO_TEST_CASE(sieve_table_reads_table1_and_interpolates_in_log_size) {
  const auto t = specimen::parse_sieve_table("2.36:100,1.18:78.1,0.6:49.1,0.3:38.3,0.15:27.5,0.075:16.9");
  BOOST_TEST(t.sieves.size() == 6u);
  BOOST_TEST(t.smallest() == 0.075e-3, tt::tolerance(1e-12));
  BOOST_TEST(t.passing(1.18e-3) == 0.781, tt::tolerance(1e-12));
  // Half way in log d between 1.18 and 2.36 mm lies half way in passing.
  BOOST_TEST(t.passing(std::sqrt(1.18e-3 * 2.36e-3)) == (0.781 + 1.0) / 2, tt::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(bad_gradation_text_is_refused_with_a_clear_message) {
  const auto refused = [](const std::string& sieves, const std::string& expected) {
    Run r(1);
    try {
      r.stage("gradation", {{"sieves", text(sieves)}});
    } catch (const Error& e) {
      const std::string what = e.what();
      BOOST_TEST_INFO("message: " << what);
      BOOST_TEST(what.find(expected) != std::string::npos);
      BOOST_TEST(what.find("sieves") != std::string::npos);  // names the parameter
      return;
    }
    BOOST_FAIL("gradation accepted '" + sieves + "'");
  };
  refused("2.36:100,1.18:80,0.6:85", "must increase with sieve size");
  refused("2.36:100,1.18:abc", "'abc' is not a number");
  refused("2.36:100,1.18 78.1", "is not 'size_mm:passing_percent'");
  refused("1.18:78.1,0.6:49.1", "passes only 78.1%");
}

BOOST_AUTO_TEST_CASE(union_volume_of_two_spheres_matches_the_lens_formula) {
  const std::vector<specimen::Point> c{{0, 0, 0}, {0.7, 0.3, 0.1}};
  const std::vector<double> r{1.0, 0.8};
  const double d = std::sqrt(0.49 + 0.09 + 0.01), R = 1.0, q = 0.8;
  const double lens =
      M_PI * std::pow(R + q - d, 2) * (d * d + 2 * d * q - 3 * q * q + 2 * d * R + 6 * q * R - 3 * R * R) / (12 * d);
  BOOST_TEST(specimen::union_volume(c, r) == sphere_volume(R) + sphere_volume(q) - lens, tt::tolerance(2e-3));
}

BOOST_AUTO_TEST_CASE(coarse_sizes_are_uniform_by_mass_in_log_d) {
  const auto t = specimen::parse_sieve_table("2.36:100,1.18:78.1,0.6:49.1");
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  const double A = 1.0, rho = 2700;  // 1 kg of aggregate: 219 g coarse, about 40000 particles
  const auto draw = specimen::draw_coarse_diameters(t, 1.18e-3, 2.36e-3, A, rho, [&] { return u(rng); });
  const double m_max = rho * M_PI / 6 * std::pow(2.36e-3, 3);
  BOOST_TEST(std::abs(draw.mass() - 0.219 * A) <= 0.5 * m_max);
  double below_mid = 0;
  for (double d : draw.diameters) {
    BOOST_TEST((d >= 1.18e-3 && d < 2.36e-3));
    if (d < std::sqrt(1.18e-3 * 2.36e-3)) below_mid += rho * M_PI / 6 * d * d * d;
  }
  BOOST_TEST(below_mid / draw.mass() == 0.5, tt::tolerance(0.02));
}

BOOST_AUTO_TEST_CASE(clumps_fill_the_coarse_fraction_without_overlap) {
  const auto& q = full_box();
  const World& w = q.run->host.world;
  BOOST_TEST(w.clumps.size() == q.coarse_diameters.size());
  BOOST_TEST(w.clumps.size() > 5000u);  // about 10800 coarse aggregates in the 40 x 40 x 80 mm box
  BOOST_TEST(q.clump_overlap <= 1e-9);
  BOOST_TEST(q.outside_box <= 1e-12);
  BOOST_TEST(q.clump_volume_error <= 0.01);  // engine voxel volume vs the volume-equivalent sphere
  std::vector<std::string> walls;
  for (const auto& wall : w.walls) walls.push_back(wall.name);
  BOOST_TEST(walls == (std::vector<std::string>{"bottom", "top", "xmin", "xmax", "ymin", "ymax"}),
             tt::per_element());
  const auto& r = *q.run;
  BOOST_TEST(r.result("elongation_mean") >= 0.6);
  BOOST_TEST(r.result("elongation_mean") <= 0.9);
  BOOST_TEST(r.result("flatness_mean") >= 0.6);
  BOOST_TEST(r.result("flatness_mean") <= 0.9);
  BOOST_TEST(r.result("members_per_clump_mean") == 5.5, tt::tolerance(0.05));
}

// The clumps (59,000 member spheres, above cell_order_from's default) go to the engine in cell order of their
// centres: a clump's nearest neighbour in space is near it in index too (in random order, as placed, the index
// distance would be about n/3 on average, and under n/10 for a fifth of the clumps only).
BOOST_AUTO_TEST_CASE(clumps_close_in_space_get_close_indices) {
  const World& w = full_box().run->host.world;
  const size_t n = w.clumps.size();
  BOOST_TEST_REQUIRE(n > 5000u);
  size_t near_in_index = 0;
  for (size_t c = 0; c < n; ++c) {
    size_t nearest = c;
    double best = 1e300;
    for (size_t d = 0; d < n; ++d)
      if (d != c && (w.clumps[d].pos - w.clumps[c].pos).squaredNorm() < best)
        best = (w.clumps[d].pos - w.clumps[c].pos).squaredNorm(), nearest = d;
    near_in_index += (nearest > c ? nearest - c : c - nearest) < n / 10;
  }
  BOOST_TEST(double(near_in_index) / double(n) >= 0.9);
}

BOOST_AUTO_TEST_CASE(gradation_of_the_full_box_matches_table1_at_the_resolved_sieves) {
  // Before the mortar exists, the fine aggregate is what the designed air voids leave for the mortar.
  const auto g = gradation_of(*full_box().run, 0.04);
  BOOST_TEST(std::abs(100 * g[0].passing - 100.0) <= 2.0);
  BOOST_TEST(std::abs(100 * g[1].passing - 78.1) <= 2.0);
}

BOOST_AUTO_TEST_CASE(gradation_of_a_finished_specimen_matches_table1) {
  const auto& s = small();
  const double air = (s.mortar_volume_before_voids - s.mortar_volume_after_voids) / s.box_volume;
  const auto g = gradation_of(*s.run, air);
  BOOST_TEST(std::abs(100 * g[0].passing - 100.0) <= 2.0);
  BOOST_TEST(std::abs(100 * g[1].passing - 78.1) <= 2.0);
  BOOST_TEST(s.run->result("passing_percent_1.18mm") == 100 * g[1].passing, tt::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(mortar_reaches_the_target_porosity_and_floats_are_gone) {
  const auto& s = small();
  BOOST_TEST(std::abs(s.porosity_after_fill - 0.33) <= 0.005);
  BOOST_TEST(s.run->result("porosity") == s.porosity_after_fill, tt::tolerance(1e-9));
  BOOST_TEST(s.below_min_contacts <= 0.02);
  BOOST_TEST(s.run->host.arrays.at("specimen_height").at(0) == 0.032, tt::tolerance(1e-12));
}

// The mortar spheres go to the engine in cell order (mortar_fill, cell_order_from 0 here): after the packing,
// contacting mortar spheres have close indices (random order would give under a quarter of the spheres apart
// for 44% of the contacts).
BOOST_AUTO_TEST_CASE(contacting_mortar_spheres_have_close_indices) {
  const World& w = small().run->host.world;
  size_t mortar = 0;
  for (size_t p = 0; p < w.particles.size(); ++p) mortar += w.particles.phase[p] == kMortar;
  size_t contacts = 0, near_in_index = 0;
  for (size_t k = 0; k < w.pairs.size(); ++k) {
    const int32_t i = w.pairs.i[k], j = w.pairs.j[k];
    if (!(w.pairs.flags[k] & kActive) || j < 0 || w.particles.phase[i] != kMortar || w.particles.phase[j] != kMortar)
      continue;
    ++contacts;
    near_in_index += size_t(std::abs(i - j)) < mortar / 4;
  }
  BOOST_TEST_REQUIRE(contacts > 100u);
  BOOST_TEST(double(near_in_index) / double(contacts) >= 0.9);
}

BOOST_AUTO_TEST_CASE(air_voids_reach_their_target) {
  const auto& s = small();
  const double air = (s.mortar_volume_before_voids - s.mortar_volume_after_voids) / s.box_volume;
  BOOST_TEST(std::abs(air - 0.04) <= 0.005);
  BOOST_TEST(s.run->result("air_voids") == air, tt::tolerance(1e-9));
}

BOOST_AUTO_TEST_CASE(same_seed_same_specimen_other_seed_another) {
  const auto& a = small();
  const auto b = build_small(7), c = build_small(8);
  const auto& pa = a.run->host.world.particles.pos;
  const auto& pb = b.run->host.world.particles.pos;
  const auto& pc = c.run->host.world.particles.pos;
  BOOST_TEST(pa.size() > 1000u);
  BOOST_TEST_REQUIRE(pa.size() == pb.size());
  size_t differ = 0;
  for (size_t p = 0; p < pa.size(); ++p) differ += pa[p] != pb[p];
  BOOST_TEST(differ == 0u);  // bit for bit
  size_t same = 0;
  for (size_t p = 0; p < std::min(pa.size(), pc.size()); ++p) same += pa[p] == pc[p];
  BOOST_TEST(same == 0u);
}
