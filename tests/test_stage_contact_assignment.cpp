// The contact_assignment stage on a small FCC block with an aggregate core (phase 0) in mortar (phase 1):
// contact laws per phase pair from Table 2 and Eqs. 1/2, bonding with a zero-force reference, the temperature
// rule, and the errors for unknown or underivable contact plugins.
#define BOOST_TEST_MODULE stage_contact_assignment
#include <boost/test/unit_test.hpp>

#include <cmath>
#include <string>

#include "test_stage_lattice_block.hpp"
#include "test_stage_run_helpers.hpp"

using test_stage::num;
using test_stage::result;
using test_stage::txt;

namespace {

constexpr double kL = 1e-3;

// 4 x 4 x 4 cells; spheres within 1.2 mm of the block centre are aggregate.
test_block::Block mixed_block(creepdem::StageHost& host) {
  const double a = kL * (1 - 1e-3) * std::sqrt(2.0), c = 2 * a;
  return test_block::fcc_block(host, 4, 4, 4, kL, 2300.0, [&](const creepdem::Vec3& x) {
    return (x - creepdem::Vec3(c, c, c)).norm() < 1.2e-3 ? 0 : 1;
  });
}

double model_param(const creepdem::StageHost& host, int model, const char* name) {
  const auto& m = host.world.models.at(size_t(model));
  const int idx = creepdem::param_index(*m.info, name);
  BOOST_REQUIRE(idx >= 0);
  return m.params(0)[idx];
}

bool throws_with(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
  } catch (const std::exception& e) {
    BOOST_TEST_MESSAGE("error: " << e.what());
    return std::string(e.what()).find(needle) != std::string::npos;
  }
  return false;
}

}  // namespace

BOOST_AUTO_TEST_CASE(micro_parameters_follow_eq1_and_eq2_at_40c) {
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, test_stage::out_dir("stage_contact_assignment"));
  mixed_block(host);
  test_stage::run(host, "contact_assignment");
  // Table 2 at 40 C as printed (MPa, MPa*s), converted here independently of the stage.
  const double E1 = 1105.924e6, E2 = 705.477e6, eta1 = 2.52e6 * 1e6, eta2 = 4.57e5 * 1e6, nu = 0.5;
  const double tol = 1e-12;
  BOOST_TEST(result(host, "assigned_mortar_mortar_k_mn_n_per_m") == 2 * E1 * kL, boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_mortar_mortar_c_kn_n_s_per_m") == 2 * eta2 * kL, boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_mortar_mortar_k_ms_n_per_m") == E1 * kL / (1 + nu),
             boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_mortar_mortar_c_ms_n_s_per_m") == eta1 * kL / (1 + nu),
             boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_mortar_mortar_k_ks_n_per_m") == E2 * kL / (1 + nu),
             boost::test_tools::tolerance(tol));
  // Eq. 2 with E = 55 GPa, G = E / 2.5, nu = 0.25 in its (1 + nu) factors (the default reading).
  const double E = 55e9, G = E / 2.5, nu2 = 0.25;
  BOOST_TEST(result(host, "assigned_aggregate_mortar_k_mn_n_per_m") == 2 * E * E1 / (E + E1) * kL,
             boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_aggregate_mortar_k_ms_n_per_m") == 2 * G * E1 / (G * (1 + nu2) + E1) * kL,
             boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_aggregate_mortar_k_ks_n_per_m") == E2 * kL / (1 + nu2),
             boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_aggregate_aggregate_k_n_n_per_m") == 2 * E * kL, boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_wall_k_n_n_per_m") == 2 * E1 * kL, boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_wall_k_s_n_per_m") == E1 * kL / (1 + nu), boost::test_tools::tolerance(tol));
  BOOST_TEST(result(host, "assigned_wall_friction") == 0.5);
  BOOST_TEST(result(host, "assigned_mortar_mortar_friction") == 0.7);

  // The laws are in the world as reported.
  const auto& W = host.world;
  const int mm = W.particle_assign[1][1].model, am = W.particle_assign[0][1].model, aa = W.particle_assign[0][0].model;
  BOOST_TEST(W.models.at(size_t(mm)).name == "burgers");
  BOOST_TEST(W.models.at(size_t(am)).name == "burgers");
  BOOST_TEST(W.models.at(size_t(aa)).name == "linear");
  BOOST_TEST(W.models.at(size_t(W.wall_assign[1].model)).name == "platen");
  BOOST_TEST(model_param(host, am, "c_mn") == 2 * eta1 * kL, boost::test_tools::tolerance(tol));
}

BOOST_AUTO_TEST_CASE(contacts_are_counted_bonded_and_stress_free) {
  creepdem::StageHost host(test_stage::registry(), 1, 40.0, test_stage::out_dir("stage_contact_assignment"));
  mixed_block(host);
  test_stage::run(host, "contact_assignment");
  auto& W = host.world;
  size_t count[3] = {0, 0, 0}, walls = 0, bonded = 0;
  double fmax = 0;
  for (size_t k = 0; k < W.pairs.size(); ++k) {
    if (!(W.pairs.flags[k] & creepdem::kActive)) continue;
    if (W.pairs.j[k] < 0) {
      ++walls;
      continue;
    }
    BOOST_TEST((W.pairs.flags[k] & creepdem::kBonded) != 0);
    ++bonded;
    const int a = W.particles.phase[W.pairs.i[k]], b = W.particles.phase[W.pairs.j[k]];
    ++count[a + b];  // 0: aggregate-aggregate, 1: aggregate-mortar, 2: mortar-mortar
    fmax = std::max(fmax, std::abs(W.pairs.fn[k]));
  }
  BOOST_TEST(count[0] > 0u);
  BOOST_TEST(count[1] > 0u);
  BOOST_TEST(result(host, "contact_count_aggregate_aggregate") == double(count[0]));
  BOOST_TEST(result(host, "contact_count_aggregate_mortar") == double(count[1]));
  BOOST_TEST(result(host, "contact_count_mortar_mortar") == double(count[2]));
  BOOST_TEST(result(host, "contact_count_wall") == double(walls));
  BOOST_TEST(result(host, "bonded_contact_count") == double(bonded));
  // Every pair of spheres closer than a diameter (the squeezed FCC neighbours), counted by brute force.
  size_t touching = 0;
  for (size_t p = 0; p < W.particles.size(); ++p)
    for (size_t q = p + 1; q < W.particles.size(); ++q)
      touching += (W.particles.pos[p] - W.particles.pos[q]).norm() < kL;
  BOOST_TEST(bonded == touching);
  // Zero-force reference: the squeezed lattice would push with k (1e-3 d) ~ 2e3 N per contact without it.
  BOOST_TEST(fmax < 1e-6);
  const auto& macro = host.arrays.at("contact_macro");
  BOOST_TEST(macro.size() == 9u);
  BOOST_TEST(macro[0] == 1105.924e6);
}

BOOST_AUTO_TEST_CASE(temperature_outside_table2_needs_all_four_macro_parameters) {
  creepdem::StageHost host(test_stage::registry(), 1, 50.0, test_stage::out_dir("stage_contact_assignment"));
  mixed_block(host);
  BOOST_TEST(throws_with([&] { test_stage::run(host, "contact_assignment"); }, "Table 2"));
  BOOST_TEST(throws_with([&] { test_stage::run(host, "contact_assignment", {{"E1", num(1e9)}}); }, "all four"));
  test_stage::run(host, "contact_assignment",
                  {{"E1", num(1e9)}, {"E2", num(6e8)}, {"eta1", num(2e12)}, {"eta2", num(4e11)}});
  BOOST_TEST(result(host, "assigned_mortar_mortar_k_kn_n_per_m") == 2 * 6e8 * kL, boost::test_tools::tolerance(1e-12));
  BOOST_TEST(test_stage::text_result(host, "macro_source") == "stage parameters");
}

BOOST_AUTO_TEST_CASE(contact_plugins_are_chosen_per_pair_by_name) {
  creepdem::StageHost host(test_stage::registry(), 1, 25.0, test_stage::out_dir("stage_contact_assignment"));
  mixed_block(host);
  // An unknown plugin name is refused with the pair named.
  BOOST_TEST(throws_with(
      [&] {
        test_stage::run(host, "contact_assignment", {{"mortar_mortar_model", txt("burgerz")}});
      },
      "did you mean 'burgers'"));
  // A plugin the stage has no rule for on that pair needs explicit parameters.
  BOOST_TEST(throws_with(
      [&] {
        test_stage::run(host, "contact_assignment", {{"aggregate_aggregate_model", txt("burgers")}});
      },
      "aggregate_aggregate_params"));
  // Swapping in `linear` for the mortar gives its instantaneous springs; extra values pass through.
  test_stage::run(host, "contact_assignment",
                  {{"mortar_mortar_model", txt("linear")}, {"mortar_mortar_params", txt("friction=0.3, gamma_n=5")}});
  BOOST_TEST(result(host, "assigned_mortar_mortar_k_n_n_per_m") == 2 * 1761.43e6 * kL,
             boost::test_tools::tolerance(1e-12));
  BOOST_TEST(result(host, "assigned_mortar_mortar_friction") == 0.3);
  BOOST_TEST(result(host, "assigned_mortar_mortar_gamma_n_per_s") == 5.0);
  BOOST_TEST(host.world.models.at(size_t(host.world.particle_assign[1][1].model)).name == "linear");
  BOOST_TEST(throws_with(
      [&] {
        test_stage::run(host, "contact_assignment", {{"wall_params", txt("k_n")}});
      },
      "key=value"));
}

BOOST_AUTO_TEST_CASE(platens_start_seated_without_the_preparation_preload) {
  // Push both platens 10 um into the block, as a pressing preparation would leave them.
  for (const char* law : {"platen", "linear"}) {
    creepdem::StageHost host(test_stage::registry(), 1, 40.0, test_stage::out_dir("stage_contact_assignment"));
    mixed_block(host);
    for (auto& w : host.world.walls)
      if (w.name == "top" || w.name == "bottom") w.point += 1e-5 * w.normal;
    test_stage::run(host, "contact_assignment", {{"wall_model", txt(law)}});
    double force = 0;
    size_t n = 0;
    const auto& W = host.world;
    for (size_t k = 0; k < W.pairs.size(); ++k)
      if ((W.pairs.flags[k] & creepdem::kActive) && W.pairs.j[k] < 0) force += W.pairs.fn[k], ++n;
    BOOST_TEST_MESSAGE(law << ": " << n << " platen contacts carry " << force << " N");
    BOOST_TEST(n > 0u);
    if (std::string(law) == "platen")
      BOOST_TEST(force == 0.0);
    else
      BOOST_TEST(force == double(n) * 2 * 1105.924e6 * kL * (1e-5 + 1e-9), boost::test_tools::tolerance(1e-6));
  }
}
