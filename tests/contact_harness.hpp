// Test helpers for contact laws: load a plugin from the build, drive one contact directly through its C
// table with prescribed motion or prescribed force (no World, no inertia), and set up small Worlds.
#pragma once
#include <creepdem/plugin_loader.hpp>
#include <creepdem/world.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace creepdem::test {

inline LoadedPlugin load_contact_plugin(const std::string& name) {
  return load_plugin_file(std::string(CREEPDEM_PLUGIN_DIR) + "/libcreepdem_" + name + ".so");
}

inline ParamMap numbers(std::initializer_list<std::pair<const char*, double>> values) {
  ParamMap m;
  for (const auto& [k, v] : values) m[k].number = v;
  return m;
}

// Validated parameters in schema order (the same path a pipeline file takes).
inline std::vector<double> resolve(const LoadedPlugin& plugin, const ParamMap& given) {
  return resolve_params(plugin.info(), given, "test").numbers;
}

// One contact driven through the plugin's C functions. Normal n = +z; shear only along +x, given as the
// increment of the shear displacement of j relative to i over each step. `overlap` and `shear` are the
// kinematics prescribed so far (end of the last step).
class ContactDriver {
 public:
  ContactDriver(const creepdem_plugin_info& info, std::vector<double> params, bool bonded, double overlap_start,
                double mass_eff = 1.0, double radius = 0.5e-3)
      : info_(info), params_(std::move(params)), bonded_(bonded), mass_eff_(mass_eff), radius_(radius) {
    overlap = overlap_start;
    if (int(params_.size()) != info_.param_count) throw std::invalid_argument("ContactDriver: wrong parameter count");
    int n = 0;
    for (int s = 0; s < info_.contact->history_slot_count; ++s)
      n += info_.contact->history_slots[s].kind == CREEPDEM_HISTORY_TANGENT_VECTOR ? 3 : 1;
    history.assign(size_t(n), 0.0);
    creepdem_contact_input in = input(0.0, overlap, 0.0);
    info_.contact->init_history(params_.data(), &in, history.data());
  }

  // Advances one step to `overlap_end` with a shear increment `dshear` along x (dt > 0 when dshear != 0).
  creepdem_contact_output step_motion(double dt, double overlap_end, double dshear) {
    const creepdem_contact_output out = trial(dt, overlap_end, dshear, history);
    overlap = overlap_end, shear += dshear, time += dt;
    return out;
  }

  // Advances one step so that the end-of-step normal force is `fn` and the x shear force is `fs`. Both are
  // affine in the end-of-step displacement (for a law without slip or separation in this step), so two
  // trials give the exact answer; the returned output is the real step taken with it.
  creepdem_contact_output step_force(double dt, double fn, double fs) {
    std::vector<double> h = history;
    const creepdem_contact_output a = trial(dt, overlap, 0.0, h);
    double kn, ks;
    info_.contact->stiffness(params_.data(), &kn, &ks);
    const double dn = std::max({std::abs(fn - a.normal_force), 1e-6 * std::abs(fn), 1e-12}) / kn;
    const double ds = std::max({std::abs(fs - a.shear_force[0]), 1e-6 * std::abs(fs), 1e-12}) / ks;
    h = history;
    const creepdem_contact_output b = trial(dt, overlap + dn, ds, h);
    const double on = overlap + dn * (fn - a.normal_force) / (b.normal_force - a.normal_force);
    const double os = ds * (fs - a.shear_force[0]) / (b.shear_force[0] - a.shear_force[0]);
    return step_motion(dt, on, os);
  }

  double stored_energy() const {
    if (!info_.contact->stored_energy) return 0.0;
    creepdem_contact_input in = input(0.0, overlap, 0.0);
    return info_.contact->stored_energy(params_.data(), &in, history.data());
  }

  std::vector<double> history;
  double overlap = 0, shear = 0, time = 0;

 private:
  creepdem_contact_input input(double dt, double overlap_end, double dshear) const {
    creepdem_contact_input in{};
    in.dt = dt;
    in.overlap = overlap_end;
    in.overlap_rate = dt > 0 ? (overlap_end - overlap) / dt : 0.0;
    in.normal[2] = 1.0;
    in.shear_velocity[0] = dt > 0 ? dshear / dt : 0.0;
    in.radius_i = in.radius_j = radius_;
    in.mass_eff = mass_eff_;
    in.bonded = bonded_ ? 1 : 0;
    return in;
  }
  creepdem_contact_output trial(double dt, double overlap_end, double dshear, std::vector<double>& h) const {
    if (dt <= 0 && dshear != 0) throw std::invalid_argument("ContactDriver: shear needs dt > 0");
    creepdem_contact_input in = input(dt, overlap_end, dshear);
    creepdem_contact_output out{};
    info_.contact->compute(params_.data(), &in, h.data(), &out);
    return out;
  }

  const creepdem_plugin_info& info_;
  std::vector<double> params_;
  bool bonded_;
  double mass_eff_, radius_;
};

// Registers a contact model and uses it for every mortar-mortar and mortar-wall contact.
inline int use_model(World& w, const LoadedPlugin& plugin, const std::vector<double>& params) {
  const int m = w.add_model(&plugin.info(), params);
  w.assign(kMortar, kMortar, m);
  w.assign_wall(kMortar, m);
  return m;
}

// Two mortar spheres of radius r: sphere 0 at `centre0`, sphere 1 at centre0 + (2 r - overlap) axis.
inline void place_pair(World& w, double r, double rho, double overlap, const Vec3& centre0 = Vec3::Zero(),
                       const Vec3& axis = Vec3::UnitZ()) {
  w.particles.add_sphere(centre0, r, rho, kMortar);
  w.particles.add_sphere(centre0 + (2 * r - overlap) * axis.normalized(), r, rho, kMortar);
  w.invalidate_pairs();
}

// Index of the pair (i, j) (j < 0: wall -j-1) in the pair list, or -1.
inline long find_pair(const World& w, int32_t i, int32_t j) {
  for (size_t k = 0; k < w.pairs.size(); ++k)
    if (w.pairs.i[k] == i && w.pairs.j[k] == j) return long(k);
  return -1;
}

// Mass scale factor that gives a sphere of mass m on a spring k the natural period `period`.
inline double mass_factor_for_period(double m, double k, double period) {
  const double target = k * std::pow(period / (2 * M_PI), 2);
  return target / m;
}

// Two-particle Worlds gain nothing from threads, and on a busy machine OpenMP's barriers cost more than
// the physics. Register with `using creepdem::test::OneThread; BOOST_TEST_GLOBAL_FIXTURE(OneThread);`.
struct OneThread {
  OneThread() { omp_set_num_threads(1); }
};

inline double rel_err(double value, double reference) { return std::abs(value - reference) / std::abs(reference); }

}  // namespace creepdem::test
