// Velocity Verlet (kick-drift-kick), as LAMMPS' nve/sphere, with PFC's optional local damping:
// each component of the out-of-balance force is reduced by alpha |F| in the direction that opposes the
// velocity. Rigid clumps are integrated as bodies (clumps.cpp); walls move with their (servo) velocity.
#include <creepdem/world.hpp>

#include <omp.h>

#include <algorithm>
#include <cmath>

namespace creepdem {

namespace {
inline Vec3 damped(const Vec3& f, const Vec3& v, double alpha) {
  if (alpha == 0) return f;
  Vec3 out = f;
  for (int d = 0; d < 3; ++d) {
    const double s = v[d] > 0 ? 1.0 : (v[d] < 0 ? -1.0 : 0.0);
    out[d] -= alpha * std::abs(f[d]) * s;
  }
  return out;
}
}  // namespace

int World::step_threads() const {
  const int most = omp_get_max_threads();
  if (most <= 1 || min_work_per_thread == 0) return most;
  const size_t work = pairs.size() + particles.size();
  return std::clamp(int(work / min_work_per_thread), 1, most);
}

void World::integrate_first_half() {
  auto& P = particles;
  const double h = 0.5 * settings.dt, dt = settings.dt, alpha = settings.local_damping;
  const size_t n = P.size();
#pragma omp parallel for schedule(static) num_threads(step_threads())
  for (size_t p = 0; p < n; ++p) {
    if (P.fixed[p] || P.clump[p] >= 0) continue;
    P.vel[p] += (h / P.mass[p]) * damped(P.force[p], P.vel[p], alpha);
    P.pos[p] += dt * P.vel[p];
    if (settings.rotation) P.omega[p] += (h / P.inertia[p]) * damped(P.torque[p], P.omega[p], alpha);
  }
  for (auto& c : clumps) {
    c.vel += (h / c.mass) * damped(c.force, c.vel, alpha);
    c.pos += dt * c.vel;
  }
  integrate_clump_rotations(h, true);
  for (auto& w : walls) w.point += dt * w.velocity;
  time += dt;
  sync_clump_members();
}

void World::integrate_second_half() {
  auto& P = particles;
  const double h = 0.5 * settings.dt, alpha = settings.local_damping;
  const size_t n = P.size();
#pragma omp parallel for schedule(static) num_threads(step_threads())
  for (size_t p = 0; p < n; ++p) {
    if (P.fixed[p] || P.clump[p] >= 0) continue;
    P.vel[p] += (h / P.mass[p]) * damped(P.force[p], P.vel[p], alpha);
    if (settings.rotation) P.omega[p] += (h / P.inertia[p]) * damped(P.torque[p], P.omega[p], alpha);
  }
  for (auto& c : clumps) c.vel += (h / c.mass) * damped(c.force, c.vel, alpha);
  integrate_clump_rotations(h, false);
  sync_clump_members();
}

void World::update_walls() {
  for (auto& w : walls) {
    if (!w.servo.active) continue;
    // Particles push the wall along -normal: compressive stress is positive.
    const double stress = -w.force.dot(w.normal) / w.servo.area;
    const double error = w.servo.target_stress - stress;  // > 0: push harder, move along +normal
    double speed;
    if (w.stiffness > 0)
      speed = w.servo.relaxation * error * w.servo.area / (w.stiffness * settings.dt);
    else
      speed = error > 0 ? w.servo.max_speed : -w.servo.max_speed;
    speed = std::clamp(speed, -w.servo.max_speed, w.servo.max_speed);
    w.velocity = speed * w.normal;
  }
}

void World::step() {
  integrate_first_half();
  compute_forces();
  integrate_second_half();
  update_walls();
  ++step_count;
}

void World::run(uint64_t steps) {
  if (step_count == 0 && !pairs_valid_) {  // first forces, over a step of zero length (no history advanced)
    const double dt = settings.dt;
    settings.dt = 0;
    compute_forces();
    settings.dt = dt;
  }
  for (uint64_t s = 0; s < steps; ++s) step();
}

}  // namespace creepdem
