#include <creepdem/bench_bonded_block.hpp>
#include <creepdem/macro_micro.hpp>
#include <creepdem/plugin_loader.hpp>
#include <omp.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>

#include "bench_storage.hpp"

namespace creepdem {

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

BondedBlockResult run_bonded_block(const BondedBlockOptions& o) {
  if (o.threads > 0) omp_set_num_threads(o.threads);
  BondedBlockResult r;
  const auto t0 = Clock::now();
  // FCC: 4 spheres a cubic cell; nearest neighbours overlapping by 2e-5 of the radius: every one a contact to
  // bond, with next to no force, so the block stays nearly at rest.
  const int m = int(std::ceil(std::cbrt(double(o.particles) / 4.0) - 1e-9));
  const double d = 2 * o.radius * (1 - 1e-5), a = std::sqrt(2.0) * d;
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  World w;
  for (int z = 0; z < m; ++z)
    for (int y = 0; y < m; ++y)
      for (int x = 0; x < m; ++x)
        for (const auto& b : basis)
          w.particles.add_sphere(Vec3((x + b[0]) * a, (y + b[1]) * a, (z + b[2]) * a), o.radius, 2400, kMortar);

  PluginRegistry registry(o.plugin_dirs);  // kept open while the World runs
  const LoadedPlugin& burgers = registry.get("burgers", CREEPDEM_KIND_CONTACT);
  const ParamMap given = burgers_params(mortar_mortar_micro(table2(40), kPaperMortarPoisson, kPaperBeamLength));
  const ResolvedParams params = resolve_params(burgers.info(), given, "bench bonded-block");
  w.assign(kMortar, kMortar, w.add_model(&burgers.info(), params.numbers));
  w.settings.gravity = Vec3::Zero();
  w.settings.rotation = true;
  r.bonded_contacts = w.bond_current_contacts();
  w.settings.dt = 0.2 * w.critical_timestep();
  r.build_s = seconds_since(t0);

  const auto t1 = Clock::now();
  for (uint64_t s = 0; s < o.steps; ++s) w.step();
  r.step_s = seconds_since(t1);

  r.particles = w.particles.size();
  r.pairs = w.pairs.size();
  r.threads = omp_get_max_threads();
  r.steps = o.steps;
  if (r.step_s > 0) {
    r.particle_steps_per_s = double(r.particles) * double(o.steps) / r.step_s;
    r.contact_updates_per_s = double(r.bonded_contacts) * double(o.steps) / r.step_s;
  }
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  r.peak_rss_bytes = double(u.ru_maxrss) * 1024.0;  // Linux reports kilobytes
  r.bytes_per_particle = bench::bytes_per_particle(w);
  r.bytes_per_pair = bench::bytes_per_pair(w);
  for (const Vec3& v : w.particles.vel) r.max_speed = std::max(r.max_speed, v.norm());
  return r;
}

}  // namespace creepdem
