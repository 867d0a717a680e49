// The Hooke-box benchmark driver (see bench_hooke_box.hpp): sets up a World from packing.txt, loads the
// `linear` plugin, and runs the step loop with LAMMPS' affine box deformation between steps.
#include <creepdem/bench_hooke_box.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/plugin_loader.hpp>
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <fstream>
#include <sstream>

#include "bench_storage.hpp"

namespace creepdem {

Packing read_packing(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("cannot open packing file '{}'", file.string()));
  Packing p;
  size_t n = 0;
  if (!(in >> n >> p.length) || !(p.length > 0))
    throw Error(fmt::format("{}: the first line must be 'N L' with L > 0", file.string()));
  p.pos.reserve(n), p.radius.reserve(n);
  for (size_t k = 0; k < n; ++k) {
    long id;
    double x, y, z, r;
    if (!(in >> id >> x >> y >> z >> r))
      throw Error(fmt::format("{}: expected {} particles 'id x y z r', could read only {}", file.string(), n, k));
    if (!(r > 0)) throw Error(fmt::format("{}: particle {} has radius {} (must be > 0)", file.string(), id, r));
    p.pos.emplace_back(x, y, z);
    p.radius.push_back(r);
  }
  return p;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// CPU time of the whole process (all threads), s.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Every thread of the team busy for `seconds` (wall clock) at once, doing nothing that the run reads.
double spin_threads(double seconds) {
  const double start = omp_get_wtime();
#pragma omp parallel
  {
    volatile uint64_t turns = 0;
    while (omp_get_wtime() - start < seconds) turns = turns + 1;
  }
  return omp_get_wtime() - start;
}

// Pairs with r < R_i + R_j at the current positions (LAMMPS' compute contact/atom, summed and halved).
size_t touching_pairs(const World& w) {
  const auto& P = w.particles;
  const auto& pl = w.pairs;
  const Vec3 L = w.box.length();
  size_t n = 0;
  for (size_t k = 0; k < pl.size(); ++k) {
    const int32_t i = pl.i[k], j = pl.j[k];
    if (j < 0) continue;
    const Vec3 d = P.pos[j] - P.pos[i] + Vec3(pl.image[0][k] * L[0], pl.image[1][k] * L[1], pl.image[2][k] * L[2]);
    const double reach = P.radius[i] + P.radius[j];
    n += d.squaredNorm() < reach * reach;
  }
  return n;
}

double translational_energy(const World& w) {
  const auto& P = w.particles;
  double e = 0;
  for (size_t p = 0; p < P.size(); ++p) e += 0.5 * P.mass[p] * P.vel[p].squaredNorm();
  return e;
}

}  // namespace

HookeBoxResult run_hooke_box(const HookeBoxOptions& o, const std::function<void(const HookeBoxSample&)>& on_sample) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  const Packing pk = read_packing(o.packing);

  World w;
  w.box.enabled = true;
  w.box.lo = Vec3::Zero();
  w.box.hi = Vec3::Constant(pk.length);
  for (size_t p = 0; p < pk.pos.size(); ++p) w.particles.add_sphere(pk.pos[p], pk.radius[p], o.density, kAggregate);

  PluginRegistry registry(o.plugin_dirs);  // keeps the plugin library open while the World runs
  const LoadedPlugin& linear = registry.get("linear", CREEPDEM_KIND_CONTACT);
  ParamMap given;
  auto set = [&](const char* key, double v) { given[key].number = v; };
  set("k_n", o.k_n), set("k_s", o.k_t), set("friction", o.friction), set("gamma_n", o.gamma_n);
  set("gamma_t", 0.0), set("limit_damping", 0.0);  // LAMMPS' gran/hooke/history neither damps shear nor clips
  const ResolvedParams params = resolve_params(linear.info(), given, "bench hooke-box");
  const int model = w.add_model(&linear.info(), params.numbers);
  if (!o.lanes_law || !o.batched_law) w.models[size_t(model)].compute_lanes = nullptr;
  if (!o.batched_law) w.models[size_t(model)].compute_batch = nullptr;
  w.assign(kAggregate, kAggregate, model);

  w.settings.dt = o.dt;
  w.settings.skin = o.skin;
  w.settings.rotation = true;  // nve/sphere
  w.settings.gravity = Vec3::Zero();
  w.settings.local_damping = 0;
  w.balance_threads = w.share_blocks = o.balance_threads;

  auto volume = [&] { return w.box.length().prod(); };
  // LAMMPS' thermo at the end of a step: the virial of this step's forces (at their branch vectors, before the
  // box deformation) over the volume after it; contacts at the positions after it.
  auto sample = [&](uint64_t step) {
    HookeBoxSample s;
    s.step = step;
    const Mat3 stress = w.virial_stress(volume());
    s.pressure = stress.trace() / 3.0;
    s.pzz = stress(2, 2);
    s.contacts = touching_pairs(w);
    s.kinetic_energy = translational_energy(w);
    return s;
  };

  HookeBoxResult r;
  r.particles = w.particles.size();
  r.steps = o.steps;
  r.threads = omp_get_max_threads();

  w.compute_forces();  // step 0, as LAMMPS' setup
  r.first = sample(0);
  r.last = r.first;
  if (on_sample) on_sample(r.first);
  const uint64_t builds0 = w.neighbor_builds;
  // LAMMPS' `fix deform ... z trate R remap x`: at the end of every step, in the World's step.
  w.set_box_deformation(Vec3(0, 0, o.strain_rate));

  if (o.warm_up_s > 0 && r.threads > 1) r.warm_up_s = spin_threads(o.warm_up_s);
  double diagnostics_s = 0;
  const auto t0 = Clock::now();
  const double cpu0 = process_cpu_s();
  for (uint64_t s = 0; s < o.steps;) {
    // The steps up to the next sample in one advance(), which fuses the integration passes between steps.
    uint64_t next = o.steps;
    if (on_sample && o.sample_every > 0) next = std::min(next, (s / o.sample_every + 1) * o.sample_every);
    w.advance(next - s);
    s = next;
    const auto td = Clock::now();
    r.last = sample(s);
    if (on_sample) on_sample(r.last);
    diagnostics_s += seconds_since(td);
  }
  r.wall_s = seconds_since(t0) - diagnostics_s;
  r.cpu_s = process_cpu_s() - cpu0 - diagnostics_s;

  r.contacts_mean = 0.5 * double(r.first.contacts + r.last.contacts);
  r.pairs = w.pairs.size();
  r.neighbor_builds = w.neighbor_builds - builds0;
  r.thread_shares = w.thread_shares();
  r.thread_resplits = w.thread_resplits();
  r.blocks_taken_over = w.blocks_taken_over();
  if (r.wall_s > 0) {
    r.particle_steps_per_s = double(r.particles) * double(r.steps) / r.wall_s;
    r.contact_updates_per_s = r.contacts_mean * double(r.steps) / r.wall_s;
  }
  r.bytes_per_particle = bench::bytes_per_particle(w);
  r.bytes_per_pair = bench::bytes_per_pair(w);
  r.bytes_per_contact = r.contacts_mean > 0 ? r.bytes_per_pair * double(r.pairs) / r.contacts_mean : 0;
  return r;
}

}  // namespace creepdem
