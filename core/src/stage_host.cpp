// The C host API handed to stage plugins: each function unpacks the opaque handle into the StageHost and
// acts on its World, blackboard and results. Errors never escape as exceptions: they become a non-zero
// return and a message for last_error().
#include <creepdem/errors.hpp>
#include <creepdem/output_hdf5.hpp>
#include <creepdem/stage_host.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace creepdem {

namespace {

StageHost& H(void* h) { return *static_cast<StageHost*>(h); }
World& W(void* h) { return H(h).world; }

// Runs `f`; on an exception stores its message and returns `fail`.
template <class F, class R> R guarded(void* h, R fail, F&& f) {
  try {
    return f();
  } catch (const std::exception& e) {
    H(h).last_error = e.what();
  } catch (...) {
    H(h).last_error = "unknown error";
  }
  return fail;
}

bool valid_wall(void* h, int w) {
  if (w >= 0 && size_t(w) < W(h).walls.size()) return true;
  H(h).last_error = fmt::format("no wall with index {}", w);
  return false;
}

bool valid_model(void* h, int m) {
  if (m >= 0 && size_t(m) < W(h).models.size()) return true;
  H(h).last_error = fmt::format("no contact model with index {}", m);
  return false;
}

const double kEmpty = 0.0;  // get_array returns a valid pointer for an empty array

const char* c_last_error(void* h) { return H(h).last_error.c_str(); }
void c_log(void* h, const char* msg) {
  H(h).log_lines.emplace_back(msg ? msg : "");
  if (H(h).on_log) H(h).on_log(msg ? msg : "");
}
void c_progress(void* h, double f, const char* what) {
  if (H(h).on_progress) H(h).on_progress(f, what ? what : "");
}
double c_uniform(void* h) { return H(h).uniform(); }
int c_interrupted(void* h) { return H(h).interrupt_flag && *H(h).interrupt_flag ? 1 : 0; }
const char* c_output_dir(void* h) { return H(h).output_dir().c_str(); }
double c_temperature(void* h) { return H(h).temperature_c(); }

int c_set_array(void* h, const char* key, const double* v, size_t n) {
  if (!key || (!v && n)) return H(h).last_error = "set_array: null key or values", 1;
  H(h).arrays[key].assign(v, v + n);
  return 0;
}
const double* c_get_array(void* h, const char* key, size_t* n) {
  auto it = H(h).arrays.find(key ? key : "");
  if (it == H(h).arrays.end()) {
    if (n) *n = 0;
    return nullptr;
  }
  if (n) *n = it->second.size();
  return it->second.empty() ? &kEmpty : it->second.data();
}
int c_set_text(void* h, const char* key, const char* value) {
  if (!key || !value) return H(h).last_error = "set_text: null key or value", 1;
  H(h).texts[key] = value;
  return 0;
}
const char* c_get_text(void* h, const char* key) {
  auto it = H(h).texts.find(key ? key : "");
  return it == H(h).texts.end() ? nullptr : it->second.c_str();
}

size_t c_particle_count(void* h) { return W(h).particles.size(); }
int32_t c_add_sphere(void* h, const double pos[3], double r, double rho, int phase, int32_t group) {
  if (!(r > 0) || !(rho > 0) || phase < 0 || phase >= kPhaseCount || !std::isfinite(pos[0] + pos[1] + pos[2])) {
    H(h).last_error = fmt::format("add_sphere: invalid radius {}, density {}, phase {} or position", r, rho, phase);
    return -1;
  }
  W(h).invalidate_pairs();
  return W(h).particles.add_sphere(Vec3(pos[0], pos[1], pos[2]), r, rho, uint8_t(phase), group);
}
int c_remove_particles(void* h, const uint8_t* flags) {
  return guarded(h, 1, [&] {
    std::vector<uint8_t> f(flags, flags + W(h).particles.size());
    W(h).remove_particles(f);
    return 0;
  });
}
// Vec3 is three contiguous doubles (Eigen, no padding), so a vector<Vec3> is a flat 3n array.
static_assert(sizeof(Vec3) == 3 * sizeof(double));
double* c_positions(void* h) {
  W(h).invalidate_pairs();  // the caller may move particles
  return W(h).particles.pos.empty() ? nullptr : W(h).particles.pos[0].data();
}
double* c_velocities(void* h) { return W(h).particles.vel.empty() ? nullptr : W(h).particles.vel[0].data(); }
double* c_radii(void* h) {
  W(h).invalidate_pairs();
  return W(h).particles.radius.data();
}
const double* c_masses(void* h) { return W(h).particles.mass.data(); }
const uint8_t* c_phases(void* h) { return W(h).particles.phase.data(); }
int32_t* c_groups(void* h) { return W(h).particles.group.data(); }
const int32_t* c_clump_ids(void* h) { return W(h).particles.clump.data(); }
uint8_t* c_fixed(void* h) { return W(h).particles.fixed.data(); }
int32_t c_add_clump(void* h, const int32_t* members, size_t n, double rho) {
  return guarded(h, int32_t(-1), [&] { return int32_t(W(h).add_clump(std::vector<int32_t>(members, members + n), rho)); });
}
size_t c_clump_count(void* h) { return W(h).clumps.size(); }
int c_set_density(void* h, double rho, int phase) {
  if (!(rho > 0)) return H(h).last_error = "set_density: density must be > 0", 1;
  auto& P = W(h).particles;
  for (size_t p = 0; p < P.size(); ++p)
    if (P.phase[p] == phase && P.clump[p] < 0) {
      const double r = P.radius[p];
      P.mass[p] = rho * 4.0 / 3.0 * M_PI * r * r * r * W(h).settings.mass_scale;
      P.inertia[p] = 0.4 * P.mass[p] * r * r;
    }
  return 0;
}

int c_add_wall(void* h, const char* name, const double point[3], const double normal[3]) {
  Vec3 n(normal[0], normal[1], normal[2]);
  if (!(n.norm() > 0)) return H(h).last_error = "add_wall: zero normal", -1;
  Wall w;
  w.name = name ? name : "";
  w.point = Vec3(point[0], point[1], point[2]);
  w.normal = n.normalized();
  W(h).walls.push_back(w);
  W(h).invalidate_pairs();
  return int(W(h).walls.size() - 1);
}
int c_find_wall(void* h, const char* name) {
  for (size_t w = 0; w < W(h).walls.size(); ++w)
    if (W(h).walls[w].name == (name ? name : "")) return int(w);
  return -1;
}
int c_get_wall(void* h, int w, creepdem_wall_state* out) {
  if (!valid_wall(h, w)) return 1;
  const Wall& x = W(h).walls[w];
  for (int d = 0; d < 3; ++d)
    out->point[d] = x.point[d], out->normal[d] = x.normal[d], out->velocity[d] = x.velocity[d], out->force[d] = x.force[d];
  out->stiffness = x.stiffness;
  out->enabled = x.enabled;
  return 0;
}
int c_set_wall_velocity(void* h, int w, const double v[3]) {
  if (!valid_wall(h, w)) return 1;
  W(h).walls[w].velocity = Vec3(v[0], v[1], v[2]);
  return 0;
}
int c_set_wall_point(void* h, int w, const double p[3]) {
  if (!valid_wall(h, w)) return 1;
  W(h).walls[w].point = Vec3(p[0], p[1], p[2]);
  W(h).invalidate_pairs();
  return 0;
}
int c_set_wall_enabled(void* h, int w, int on) {
  if (!valid_wall(h, w)) return 1;
  // Unchanged: nothing to do. (A rebuilt pair list has its pairs in another order, which changes the last
  // digits of every force sum: a stage resumed from a checkpoint that disables its walls again must not.)
  if (W(h).walls[w].enabled == (on != 0)) return 0;
  W(h).walls[w].enabled = on != 0;
  W(h).walls[w].force.setZero();
  W(h).invalidate_pairs();
  return 0;
}
int c_set_wall_servo(void* h, int w, double target, double area, double relaxation, double max_speed) {
  if (!valid_wall(h, w)) return 1;
  Servo& s = W(h).walls[w].servo;
  if (target <= 0) {
    s.active = false;
    W(h).walls[w].velocity.setZero();
    return 0;
  }
  if (!(area > 0) || !(relaxation > 0 && relaxation <= 1) || !(max_speed > 0))
    return H(h).last_error = fmt::format("set_wall_servo: area {} must be > 0, relaxation {} in (0, 1], max speed {} > 0",
                                         area, relaxation, max_speed),
           1;
  s = Servo{true, target, area, relaxation, max_speed};
  return 0;
}

int c_add_contact_model(void* h, const char* plugin, size_t n, const char* const* keys, const double* values) {
  return guarded(h, -1, [&] {
    const LoadedPlugin& p = H(h).registry().get(plugin ? plugin : "", CREEPDEM_KIND_CONTACT);
    ParamMap given;
    for (size_t k = 0; k < n; ++k) given[keys[k]] = ParamValue{values[k], std::nullopt};
    const ResolvedParams r = resolve_params(p.info(), given, fmt::format("contact model '{}'", plugin));
    return W(h).add_model(&p.info(), r.numbers);
  });
}
int c_model_param_count(void* h, int m) { return valid_model(h, m) ? W(h).models[m].param_count : -1; }
int c_model_param_index(void* h, int m, const char* name) {
  return valid_model(h, m) ? param_index(*W(h).models[m].info, name ? name : "") : -1;
}
int c_get_model_params(void* h, int m, uint32_t set, double* out) {
  if (!valid_model(h, m)) return 1;
  const ContactModel& cm = W(h).models[m];
  if (cm.param_count && set >= cm.param_table.size() / cm.param_count)
    return H(h).last_error = fmt::format("model {} has no parameter set {}", m, set), 1;
  std::copy_n(cm.params(set), cm.param_count, out);
  return 0;
}
int64_t c_add_param_set(void* h, int m, const double* values) {
  if (!valid_model(h, m)) return -1;
  ContactModel& cm = W(h).models[m];
  std::vector<double> v(values, values + cm.param_count);
  // Per-set values get the same checks as the schema gives user input.
  for (int k = 0; k < cm.param_count; ++k) {
    const auto& s = cm.info->params[k];
    if (s.type == CREEPDEM_PARAM_NUMBER && (!(v[k] >= s.min_value) || !(v[k] <= s.max_value)))
      return H(h).last_error = fmt::format("add_param_set: '{}' = {} out of range [{}, {}]", s.name, v[k], s.min_value,
                                           s.max_value),
             -1;
  }
  char err[512] = {0};
  if (cm.info->contact->check_params(v.data(), err, sizeof err) != 0) return H(h).last_error = err, -1;
  return int64_t(cm.add_param_set(v));
}
int c_assign(void* h, int a, int b, int m, uint32_t set) {
  if (!valid_model(h, m)) return 1;
  return guarded(h, 1, [&] { return W(h).assign(a, b, m, set), 0; });
}
int c_assign_wall(void* h, int phase, int m, uint32_t set) {
  if (!valid_model(h, m)) return 1;
  return guarded(h, 1, [&] { return W(h).assign_wall(phase, m, set), 0; });
}

size_t c_pair_count(void* h) {
  return guarded(h, size_t(0), [&] {
    W(h).compute_forces();
    return W(h).pairs.size();
  });
}
const int32_t* c_pair_i(void* h) { return W(h).pairs.i.data(); }
const int32_t* c_pair_j(void* h) { return W(h).pairs.j.data(); }
const uint8_t* c_pair_flags(void* h) { return W(h).pairs.flags.data(); }
const uint16_t* c_pair_model(void* h) { return W(h).pairs.model.data(); }
uint32_t* c_pair_param_set(void* h) { return W(h).pairs.param_set.data(); }
const double* c_pair_fn(void* h) { return W(h).pairs.fn.data(); }
size_t c_bond(void* h) {
  return guarded(h, size_t(0), [&] { return W(h).bond_current_contacts(); });
}
void c_reassign(void* h) { W(h).reassign_contact_models(); }

double c_get_dt(void* h) { return W(h).settings.dt; }
int c_set_dt(void* h, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) return H(h).last_error = fmt::format("time step {} must be > 0", dt), 1;
  W(h).settings.dt = dt;
  return 0;
}
double c_critical_dt(void* h) {
  return guarded(h, 0.0, [&] {
    W(h).compute_forces();
    return W(h).critical_timestep();
  });
}
int c_scale_masses(void* h, double f) {
  return guarded(h, 1, [&] { return W(h).scale_masses(f), 0; });
}
double c_mass_scale(void* h) { return W(h).settings.mass_scale; }
int c_set_damping(void* h, double a) {
  if (!(a >= 0 && a < 1)) return H(h).last_error = fmt::format("local damping {} must be in [0, 1)", a), 1;
  W(h).settings.local_damping = a;
  return 0;
}
int c_set_gravity(void* h, const double g[3]) {
  W(h).settings.gravity = Vec3(g[0], g[1], g[2]);
  return 0;
}
double c_time(void* h) { return W(h).time; }
int c_set_time(void* h, double t) {
  W(h).time = t;
  return 0;
}
int c_run_steps(void* h, uint64_t n) {
  return guarded(h, 1, [&] {
    World& w = W(h);
    const uint64_t every = std::max<uint64_t>(1, H(h).fault_check_interval);
    // In runs of up to 64 steps (World::advance fuses the integration between the steps of a run), each ending
    // where the interrupt flag or the next fault check is looked at, as if stepped one at a time.
    for (uint64_t done = 0; done < n;) {
      if (c_interrupted(h)) throw Error("interrupted");
      const uint64_t steps = std::min({n - done, uint64_t(64), every - w.step_count % every});
      w.advance(steps);
      done += steps;
      if ((w.step_count % every) == 0) H(h).check_faults();
    }
    H(h).check_faults();
    return 0;
  });
}
double c_ke(void* h) { return W(h).kinetic_energy(); }
double c_se(void* h) { return W(h).stored_energy(); }
size_t c_active(void* h) { return W(h).active_contacts(); }

int c_set_result(void* h, const char* key, double v) {
  if (!key || !*key) return H(h).last_error = "set_result: empty key", 1;
  for (auto& r : H(h).results)
    if (r.first == key) return r.second = v, 0;
  H(h).results.emplace_back(key, v);
  return 0;
}
int c_set_result_text(void* h, const char* key, const char* v) {
  if (!key || !*key || !v) return H(h).last_error = "set_result_text: empty key or value", 1;
  for (auto& r : H(h).results)
    if (r.first == key) return r.second = std::string(v), 0;
  H(h).results.emplace_back(key, std::string(v));
  return 0;
}
int c_add_curve_row(void* h, const char* curve, double t, double s, double temp, double strain) {
  if (!curve || !*curve || std::strchr(curve, ',') || std::strchr(curve, '\n'))
    return H(h).last_error = "add_curve_row: curve name must be non-empty without commas or newlines", 1;
  if (!std::isfinite(t) || !std::isfinite(s) || !std::isfinite(temp) || !std::isfinite(strain))
    return H(h).last_error = fmt::format("add_curve_row: non-finite value in curve '{}' at t = {}", curve, t), 1;
  H(h).curves.push_back({curve, t, s, temp, strain});
  return 0;
}
int c_record(void* h, size_t n, const char* const* names, const char* const* units, const double* values) {
  TimeSeries& ts = H(h).series;
  if (ts.names.empty()) {
    for (size_t k = 0; k < n; ++k) ts.names.emplace_back(names[k]), ts.units.emplace_back(units ? units[k] : "");
  } else if (ts.names.size() != n) {
    return H(h).last_error = fmt::format("record: {} columns, but the series has {}", n, ts.names.size()), 1;
  }
  for (size_t k = 0; k < n; ++k)
    if (ts.names[k] != names[k])
      return H(h).last_error = fmt::format("record: column {} is '{}', expected '{}'", k, names[k], ts.names[k]), 1;
  ts.rows.emplace_back(values, values + n);
  return 0;
}
int c_snapshot(void* h, const char* label) {
  return guarded(h, 1, [&] {
    const std::string name = label ? label : "";
    H(h).snapshots.emplace_back(W(h).time, name);
    if (H(h).on_snapshot) H(h).on_snapshot(name);
    else H(h).write_state(fmt::format("snapshot_{}_step{}.h5", name, W(h).step_count), "snapshot", name);
    return 0;
  });
}

// What the quasi-static solver's linear solves are and cost, as the first step that shows it found out.
std::string linear_solver_text(const QuasiStaticStats& st) {
  if (st.multigrid)
    return fmt::format("quasi-static: {} unknowns, {} contacts; conjugate gradients preconditioned by algebraic "
                       "multigrid (hypre BoomerAMG), set up in {:.2f} s, {} iterations in the first step",
                       st.dofs, st.contacts, st.multigrid_seconds, st.cg_iterations);
  if (st.direct)
    return fmt::format("quasi-static: {} unknowns, {} contacts; sparse factor {:.1f} MB, factorised in {:.2f} s (its "
                       "flops: {:.0f} solves with it)",
                       st.dofs, st.contacts, st.factor_bytes / 1e6, st.factor_seconds, st.factor_over_solve);
  return fmt::format("quasi-static: {} unknowns, {} contacts; conjugate gradients ({}), {} iterations in the first step",
                     st.dofs, st.contacts,
                     st.factor_bytes > 0
                         ? fmt::format("the factor would take {:.1f} MB, above the memory budget", st.factor_bytes / 1e6)
                         : std::string("above direct_max_dofs"),
                     st.cg_iterations);
}

int c_quasi_static_step(void* h, double dt, int wall, double stress, double area, double* stats) {
  if (!valid_wall(h, wall)) return 1;
  return guarded(h, 1, [&] {
    StageHost& host = H(h);
    if (c_interrupted(h)) throw Error("interrupted");  // Ctrl-C / SIGTERM between quasi-static steps
    if (!host.quasi_static)
      host.quasi_static = std::make_unique<QuasiStaticSolver>(host.world, host.quasi_static_options);
    const auto t0 = std::chrono::steady_clock::now();
    const QuasiStaticStats st = host.quasi_static->step(dt, {WallLoad{wall, stress, area}});
    const double step_wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    // A slow step, and every step of the multigrid solver (large specimens), says what it spent: what decides
    // the wall time, and what to tune.
    if ((step_wall > 30 || st.multigrid) && host.on_log)
      host.on_log(fmt::format("quasi-static step to t = {:.6g} s (dt {:.3g} s): {:.1f} s; {} iterations, {} "
                              "factorisations, {} multigrid set-ups and {} refreshes ({:.1f} s), {} corrections, {} "
                              "halvings",
                              host.world.time, dt, step_wall, st.cg_iterations, st.factorisations,
                              st.multigrid_setups, st.multigrid_refreshes, st.multigrid_seconds, st.corrections,
                              st.halvings));
    // What the linear solver costs is the first thing to know of a large specimen: say it once.
    const bool announced = host.quasi_static_logged;
    if (!host.quasi_static_logged && host.on_log &&
        (st.multigrid || st.factor_bytes > 0 || (!st.direct && st.cg_iterations > 0))) {
      host.quasi_static_logged = true;
      host.on_log(linear_solver_text(st));
    }
    // What the solver spent, summed over the run (summary.json): how often it factorised, corrected and
    // halved is what decides the wall time of a large specimen. Kept in the results, which a checkpoint holds,
    // so a resumed run sums on from where it stopped.
    const auto add_result = [&](const char* key, double v) {
      for (auto& r : host.results)
        if (r.first == key) return void(r.second = std::get<double>(r.second) + v);
      host.results.emplace_back(key, v);
    };
    add_result("quasi_static_factorisations", st.factorisations);
    add_result("quasi_static_corrections", st.corrections);
    add_result("quasi_static_halvings", st.halvings);
    add_result("quasi_static_cg_iterations_total", st.cg_iterations);
    if (st.multigrid) add_result("quasi_static_multigrid_setups", st.multigrid_setups);
    if (st.multigrid) add_result("quasi_static_multigrid_refreshes", st.multigrid_refreshes);
    if (st.factorisations > 0 && announced && host.on_log && st.factor_seconds > 60)
      host.on_log(fmt::format("quasi-static: factorised again at t = {:.6g} s ({} in this step, {:.1f} s)",
                              host.world.time, st.factorisations, st.factor_seconds));
    if (stats) stats[0] = st.cg_iterations, stats[1] = st.residual_after, stats[2] = double(st.released);
    host.check_faults();
    return 0;
  });
}

int c_stop_clumps(void* h) {
  return guarded(h, 1, [&] {
    W(h).stop_clumps();
    return 0;
  });
}

int c_checkpoint(void* h) {
  return guarded(h, 1, [&] {
    StageHost& host = H(h);
    // The kept factorisation is only a preconditioner, but it changes the solution in its last digits: drop it
    // at every safe point so that a run resumed here and one that went on compute the same numbers.
    host.quasi_static.reset();
    if (host.on_checkpoint) host.on_checkpoint();
    return 0;
  });
}

const creepdem_host_api kApi = [] {
  creepdem_host_api a{};
  a.abi_major = CREEPDEM_ABI_MAJOR;
  a.abi_minor = CREEPDEM_ABI_MINOR;
  a.struct_size = sizeof(creepdem_host_api);
  a.last_error = c_last_error, a.log = c_log, a.progress = c_progress, a.random_uniform = c_uniform;
  a.interrupted = c_interrupted, a.output_dir = c_output_dir, a.temperature_c = c_temperature;
  a.set_array = c_set_array, a.get_array = c_get_array, a.set_text = c_set_text, a.get_text = c_get_text;
  a.particle_count = c_particle_count, a.add_sphere = c_add_sphere, a.remove_particles = c_remove_particles;
  a.positions = c_positions, a.velocities = c_velocities, a.radii = c_radii, a.masses = c_masses;
  a.phases = c_phases, a.groups = c_groups, a.clump_ids = c_clump_ids, a.fixed_flags = c_fixed;
  a.add_clump = c_add_clump, a.clump_count = c_clump_count, a.set_density = c_set_density;
  a.add_wall = c_add_wall, a.find_wall = c_find_wall, a.get_wall = c_get_wall;
  a.set_wall_velocity = c_set_wall_velocity, a.set_wall_point = c_set_wall_point;
  a.set_wall_enabled = c_set_wall_enabled, a.set_wall_servo = c_set_wall_servo;
  a.add_contact_model = c_add_contact_model, a.model_param_count = c_model_param_count;
  a.model_param_index = c_model_param_index, a.get_model_params = c_get_model_params;
  a.add_param_set = c_add_param_set, a.assign_contacts = c_assign, a.assign_wall_contacts = c_assign_wall;
  a.pair_count = c_pair_count, a.pair_i = c_pair_i, a.pair_j = c_pair_j, a.pair_flags = c_pair_flags;
  a.pair_model = c_pair_model, a.pair_param_set = c_pair_param_set, a.pair_normal_force = c_pair_fn;
  a.bond_current_contacts = c_bond, a.reassign_contact_models = c_reassign;
  a.get_timestep = c_get_dt, a.set_timestep = c_set_dt, a.critical_timestep = c_critical_dt;
  a.scale_masses = c_scale_masses, a.mass_scale = c_mass_scale, a.set_local_damping = c_set_damping;
  a.set_gravity = c_set_gravity, a.time = c_time, a.set_time = c_set_time, a.run_steps = c_run_steps;
  a.kinetic_energy = c_ke, a.stored_energy = c_se, a.active_contact_count = c_active;
  a.set_result = c_set_result, a.set_result_text = c_set_result_text, a.add_curve_row = c_add_curve_row;
  a.record = c_record, a.snapshot = c_snapshot;
  a.quasi_static_step = c_quasi_static_step;
  a.checkpoint = c_checkpoint;
  a.stop_clumps = c_stop_clumps;
  return a;
}();

}  // namespace

StageHost::StageHost(const PluginRegistry& registry, uint64_t seed, double temperature_c, std::filesystem::path out)
    : registry_(registry), rng_(seed), temperature_c_(temperature_c), output_dir_(std::move(out)) {}

StageHost::~StageHost() = default;

const creepdem_host_api* StageHost::api() const { return &kApi; }

std::filesystem::path StageHost::write_state(const std::string& file_name, const std::string& attribute,
                                             const std::string& value) const {
  const auto file = output_dir_ / file_name;
  ResultsFile h5(file.string());
  h5.set_run_attribute(attribute, value);
  h5.write_snapshot(world);
  h5.close();
  return file;
}

void StageHost::check_faults() {
  const auto fault = faults.check(world);
  if (!fault) return;
  std::string where;
  try {
    where = fmt::format("; state written to {}",
                        write_state(fmt::format("fault_step{}.h5", world.step_count), "fault", fault->what).string());
  } catch (const std::exception& e) {
    where = fmt::format("; the state could not be written: {}", e.what());
  }
  throw Error(fault->what + where);
}

void StageHost::run_stage(const LoadedPlugin& plugin, const ResolvedParams& params, const std::string& where) {
  if (!plugin.is_stage()) throw Error(fmt::format("{}: plugin '{}' is not a stage", where, plugin.name()));
  std::vector<const char*> texts;
  for (const auto& t : params.texts) texts.push_back(t.c_str());
  char err[2048] = {0};
  last_error.clear();
  const int rc = plugin.info().stage->run(params.numbers.data(), texts.data(), &kApi, this, err, sizeof err);
  if (rc != 0) throw Error(fmt::format("{}: stage '{}' failed: {}", where, plugin.name(), err[0] ? err : last_error));
}

}  // namespace creepdem
