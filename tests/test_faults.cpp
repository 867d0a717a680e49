// Numerical faults stop a run with a clear message and a snapshot: a time step above critical, a load the
// contacts cannot carry, a non-finite value in the state, a kinetic-energy jump. (A platen that cannot hold its
// stress: test_stage_loading.)
#define BOOST_TEST_MODULE faults
#include <boost/test/unit_test.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/faults.hpp>
#include <creepdem/stage_host.hpp>

#include <cmath>
#include <filesystem>

namespace fs = std::filesystem;
using namespace creepdem;

namespace {
const PluginRegistry& registry() {
  static PluginRegistry r(std::vector<fs::path>{CREEPDEM_PLUGIN_DIR});
  return r;
}
fs::path outdir(const std::string& name) {
  fs::path p = fs::temp_directory_path() / ("creepdem_test_faults_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}
// Two mortar spheres of 1 mm pressed together, linear contacts of stiffness k.
void two_spheres(StageHost& host, double k) {
  const auto* api = host.api();
  const double a[3] = {0, 0, 0}, b[3] = {0.95e-3, 0, 0};
  api->add_sphere(&host, a, 0.5e-3, 2300, kMortar, -1);
  api->add_sphere(&host, b, 0.5e-3, 2300, kMortar, -1);
  const char* keys[] = {"k_n"};
  const double vals[] = {k};
  const int m = api->add_contact_model(&host, "linear", 1, keys, vals);
  BOOST_REQUIRE_GE(m, 0);
  api->assign_contacts(&host, kMortar, kMortar, m, 0);
  // Bonded, so an unstable step cannot end the contact by throwing the spheres apart; a small push.
  BOOST_REQUIRE_EQUAL(api->bond_current_contacts(&host), 1u);
  api->reassign_contact_models(&host);
  api->velocities(&host)[0] = 1e-3;
}
// The same pair at a fifth of the critical step, checked every 10 steps, run 50 steps without a fault: the
// state the next two tests spoil.
const creepdem_host_api* stable_pair_running(StageHost& host) {
  two_spheres(host, 1e6);
  const auto* api = host.api();
  api->set_timestep(&host, 0.2 * api->critical_timestep(&host));
  host.fault_check_interval = 10;
  BOOST_REQUIRE_EQUAL(api->run_steps(&host, 50), 0);
  return api;
}
}  // namespace

BOOST_AUTO_TEST_CASE(time_step_above_critical_is_caught) {
  StageHost host(registry(), 1, 40, outdir("dt"));
  two_spheres(host, 1e6);
  const auto* api = host.api();
  const double dtc = api->critical_timestep(&host);
  BOOST_REQUIRE_GT(dtc, 0.0);
  api->set_timestep(&host, 5 * dtc);
  host.fault_check_interval = 10;
  const int rc = api->run_steps(&host, 100000);
  BOOST_TEST(rc != 0);
  const std::string msg = api->last_error(&host);
  BOOST_TEST_MESSAGE("fault: " << msg);
  BOOST_TEST((msg.find("critical") != std::string::npos || msg.find("overlaps") != std::string::npos));
  BOOST_TEST(msg.find("fault_step") != std::string::npos);  // a snapshot to inspect
  BOOST_TEST(host.world.step_count < 100000u);              // it stopped early
  // The same system at half the critical step runs without a fault.
  StageHost ok(registry(), 1, 40, outdir("dt_ok"));
  two_spheres(ok, 1e6);
  ok.api()->set_timestep(&ok, 0.5 * ok.api()->critical_timestep(&ok));
  BOOST_TEST(ok.api()->run_steps(&ok, 2000) == 0);
}

BOOST_AUTO_TEST_CASE(excessive_overlap_is_caught) {
  StageHost host(registry(), 1, 40, outdir("overlap"));
  const auto* api = host.api();
  const double x[3] = {0, 0, 0.5e-3}, p[3] = {0, 0, 0}, n[3] = {0, 0, 1};
  api->add_sphere(&host, x, 0.5e-3, 2300, kMortar, -1);
  api->add_wall(&host, "bottom", p, n);
  const char* keys[] = {"k_n"};
  const double vals[] = {1.0};  // far too soft for the load below
  const int m = api->add_contact_model(&host, "linear", 1, keys, vals);
  api->assign_wall_contacts(&host, kMortar, m, 0);
  const double g[3] = {0, 0, -1e3};
  api->set_gravity(&host, g);
  api->set_local_damping(&host, 0.7);
  api->set_timestep(&host, 1e-4);
  const int rc = api->run_steps(&host, 200000);
  BOOST_TEST(rc != 0);
  const std::string msg = api->last_error(&host);
  BOOST_TEST_MESSAGE("fault: " << msg);
  BOOST_TEST(msg.find("overlaps") != std::string::npos);
  BOOST_TEST(msg.find("wall 'bottom'") != std::string::npos);
}

// A value that is not a number anywhere in the state (here a velocity, as a broken contact law or a bad input
// would leave it) stops the run at the next check with the step and a snapshot.
BOOST_AUTO_TEST_CASE(a_nan_in_the_state_is_caught) {
  StageHost host(registry(), 1, 40, outdir("nan"));
  const auto* api = stable_pair_running(host);
  api->velocities(&host)[4] = std::nan("");
  BOOST_TEST(api->run_steps(&host, 1000) != 0);
  const std::string msg = api->last_error(&host);
  BOOST_TEST_MESSAGE("fault: " << msg);
  BOOST_TEST(msg.find("non-finite") != std::string::npos);
  BOOST_TEST(msg.find("step") != std::string::npos);
  BOOST_TEST(msg.find("fault_step") != std::string::npos);
  BOOST_TEST(host.world.step_count < 1050u);
}

// A jump that leaves the kinetic energy far below the stored energy is not a blow-up: a mass-scaled specimen
// creeping almost at rest (8e-17 J) jumped 5e6-fold as a contact formed, still at ~1e-4 of its stored energy.
// The monitor lets such a jump pass (under kinetic_stored_floor = 1e-3 of the stored energy) and still stops
// one to the stored energy's order.
BOOST_AUTO_TEST_CASE(a_jump_far_below_the_stored_energy_is_not_a_fault) {
  StageHost host(registry(), 1, 40, outdir("quiet_jump"));
  stable_pair_running(host);
  creepdem::World& w = host.world;
  const double stored = w.stored_energy();
  BOOST_REQUIRE_GT(stored, 0.0);
  const auto scale_kinetic = [&](double factor) {
    for (auto& v : w.particles.vel) v *= std::sqrt(factor);
  };
  scale_kinetic(1e-14 * stored / w.kinetic_energy());  // nearly at rest
  creepdem::FaultMonitor monitor;
  BOOST_TEST(!monitor.check(w).has_value());
  scale_kinetic(1e7);  // 1e7 times as much, 1e-7 of the stored energy
  BOOST_TEST(w.kinetic_energy() == 1e-7 * stored, boost::test_tools::tolerance(1e-6));
  BOOST_TEST(!monitor.check(w).has_value());
  scale_kinetic(1e7);  // as much as the stored energy
  const auto fault = monitor.check(w);
  BOOST_REQUIRE(fault.has_value());
  BOOST_TEST(fault->what.find("kinetic energy jumped") != std::string::npos);
}

// A kinetic energy that jumps by more than max_kinetic_jump between two checks (here a kick of 1e4 times the
// spheres' speed, which a stable integration never gives) is a fault too.
BOOST_AUTO_TEST_CASE(a_kinetic_energy_jump_is_caught) {
  StageHost host(registry(), 1, 40, outdir("jump"));
  const auto* api = stable_pair_running(host);
  double* v = api->velocities(&host);
  for (int d = 0; d < 6; ++d) v[d] *= 1e4;
  BOOST_TEST(api->run_steps(&host, 1000) != 0);
  const std::string msg = api->last_error(&host);
  BOOST_TEST_MESSAGE("fault: " << msg);
  BOOST_TEST(msg.find("kinetic energy jumped") != std::string::npos);
  BOOST_TEST(msg.find("fault_step") != std::string::npos);
}
