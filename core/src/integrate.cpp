// Velocity Verlet (kick-drift-kick), as LAMMPS' nve/sphere, with PFC's optional local damping:
// each component of the out-of-balance force is reduced by alpha |F| in the direction that opposes the
// velocity. Rigid clumps are integrated as bodies (clumps.cpp); walls move with their (servo) velocity.
// advance() does between two steps in one pass over the particles what step() does in two (three with a
// deforming box): the passes read and write some 200 B a particle, more than the caches near the core hold. That
// pass runs in the force evaluation's parallel region, each thread's part as soon as its sums are complete
// (World::evaluate_forces), and yields the largest displacement the next evaluation's rebuild test needs:
// 1,500 Hooke-box steps on two threads 1-3% less time than with two parallel regions of their own.
#include <creepdem/errors.hpp>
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

// A half kick: the velocity (or spin) v after half a step h of the force (or torque) f on a mass (or inertia) m,
// given as h / m, with the local damping alpha. Every integration pass kicks with this one expression, so step()'s
// passes and advance()'s fused one give the same bits. Damping = false: alpha is known to be 0 (no test).
template <bool Damping = true>
inline Vec3 half_kicked(const Vec3& v, const Vec3& f, double h_over_m, double alpha) {
  return v + h_over_m * (Damping ? damped(f, v, alpha) : f);
}

// The end of a step's box deformation: along each deforming axis, the new length and bounds and the old
// bounds that fractional coordinates are taken in (the same expressions wherever it is applied).
struct BoxRemap {
  bool axis[3] = {false, false, false};
  double len[3] = {}, old_lo[3] = {}, inv_old[3] = {}, new_lo[3] = {}, new_hi[3] = {};
  void apply(Vec3& x) const {
    for (int d = 0; d < 3; ++d)
      if (axis[d]) x[d] = len[d] * ((x[d] - old_lo[d]) * inv_old[d]) + new_lo[d];
  }
};

BoxRemap remap_at(const BoxDeformation& D, const PeriodicBox& box, double time) {
  BoxRemap r;
  for (int d = 0; d < 3; ++d) {
    if (D.rate[d] == 0) continue;
    const double mid = 0.5 * (D.lo0[d] + D.hi0[d]);
    r.axis[d] = true;
    r.len[d] = (D.hi0[d] - D.lo0[d]) * std::exp(D.rate[d] * (time - D.t0));
    r.old_lo[d] = box.lo[d];
    r.inv_old[d] = 1.0 / (box.hi[d] - box.lo[d]);
    r.new_lo[d] = mid - 0.5 * r.len[d];
    r.new_hi[d] = mid + 0.5 * r.len[d];
  }
  return r;
}

// The pass between two steps over one thread's particles, for one combination of damping (alpha != 0), rotation
// and a deforming box: each free particle's second half kick, its position remapped with the box, the next step's
// first half kick and drift, the same operations in the same order as step()'s passes. With build_pos (the
// positions at the pair list's build), it returns the largest squared displacement since then of the particles
// it moved, so that the next force evaluation need not pass over them again to find it (not for clump members,
// which their clump moves later: the caller passes none with clumps).
template <bool Damping, bool Rotation, bool Remap>
double between_steps_part(Particles& P, double h, double dt, double alpha, const BoxRemap& remap,
                          const ParticleSplit::Part& mine, const Vec3* build_pos) {
  double moved2 = 0;
  for (size_t e = mine.begin; e < mine.end; ++e) {
    const size_t p = mine.particle(e);
    Vec3 x = P.pos[p];
    if constexpr (Remap) remap.apply(x);
    if (P.fixed[p] || P.clump[p] >= 0) {  // moved by the deformation only (members: then by their clump)
      if constexpr (Remap) P.pos[p] = x;
    } else {
      const double hm = h / P.mass[p];
      const Vec3 f = P.force[p];
      Vec3 v = P.vel[p];
      v = half_kicked<Damping>(v, f, hm, alpha);  // this step's second half kick
      v = half_kicked<Damping>(v, f, hm, alpha);  // the next step's first half kick, with the same force
      P.vel[p] = v;
      x = x + dt * v;
      P.pos[p] = x;
      if constexpr (Rotation) {
        const double hi = h / P.inertia[p];
        const Vec3 t = P.torque[p];
        Vec3 w = P.omega[p];
        w = half_kicked<Damping>(w, t, hi, alpha);
        w = half_kicked<Damping>(w, t, hi, alpha);
        P.omega[p] = w;
      }
    }
    if (build_pos) moved2 = std::max(moved2, (x - build_pos[p]).squaredNorm());
  }
  return moved2;
}

// What the box's deformation does besides moving the particles: the clumps' centres move with it, and the box
// takes its new bounds.
void remap_clumps_and_box(std::vector<Clump>& clumps, PeriodicBox& box, const BoxRemap& r) {
  for (auto& c : clumps) r.apply(c.pos);
  for (int d = 0; d < 3; ++d)
    if (r.axis[d]) box.lo[d] = r.new_lo[d], box.hi[d] = r.new_hi[d];
}
}  // namespace

void World::set_box_deformation(const Vec3& rate) {
  if (!rate.allFinite()) throw Error("box deformation: a strain rate is not finite");
  if ((rate.array() != 0).any() && !box.enabled)
    throw Error("box deformation: the World has no periodic box to deform");
  box_deformation_.rate = rate;
  box_deformation_.lo0 = box.lo;
  box_deformation_.hi0 = box.hi;
  box_deformation_.t0 = time;
}

void World::deform_box() {
  if (!box_deformation_.active()) return;
  const BoxRemap r = remap_at(box_deformation_, box, time);
  auto& pos = particles.pos;
  const ParticleSplit split = particle_split();
#pragma omp parallel num_threads(step_threads())
  {
    const ParticleSplit::Part mine = split.part(size_t(omp_get_thread_num()), size_t(omp_get_num_threads()));
    for (size_t e = mine.begin; e < mine.end; ++e) r.apply(pos[mine.particle(e)]);
  }
  remap_clumps_and_box(clumps, box, r);
}

int World::step_threads() const {
  const int most = omp_get_max_threads();
  if (most <= 1 || min_work_per_thread == 0) return most;
  const size_t work = pairs.size() + particles.size();
  return std::clamp(int(work / min_work_per_thread), 1, most);
}

// The first half kick of the clumps (and their drift), the walls' move, the clock, the members' sync.
void World::first_half_of_bodies() {
  const double h = 0.5 * settings.dt, dt = settings.dt, alpha = settings.local_damping;
  for (auto& c : clumps) {
    c.vel = half_kicked(c.vel, c.force, h / c.mass, alpha);
    c.pos += dt * c.vel;
  }
  integrate_clump_rotations(h, true);
  for (auto& w : walls) w.point += dt * w.velocity;
  time += dt;
  sync_clump_members();
}

// The second half kick of the clumps.
void World::second_half_of_bodies() {
  const double h = 0.5 * settings.dt, alpha = settings.local_damping;
  for (auto& c : clumps) c.vel = half_kicked(c.vel, c.force, h / c.mass, alpha);
  integrate_clump_rotations(h, false);
}

namespace {
// Every free particle's half kick of h (velocity and, with rotation, spin), then, with `drift`, its drift over dt.
void half_kick_particles(Particles& P, const ParticleSplit& split, int threads, double h, bool drift, double dt,
                         double alpha, bool rotation) {
#pragma omp parallel num_threads(threads)
  {
    const ParticleSplit::Part mine = split.part(size_t(omp_get_thread_num()), size_t(omp_get_num_threads()));
    for (size_t e = mine.begin; e < mine.end; ++e) {
      const size_t p = mine.particle(e);
      if (P.fixed[p] || P.clump[p] >= 0) continue;
      P.vel[p] = half_kicked(P.vel[p], P.force[p], h / P.mass[p], alpha);
      if (drift) P.pos[p] += dt * P.vel[p];
      if (rotation) P.omega[p] = half_kicked(P.omega[p], P.torque[p], h / P.inertia[p], alpha);
    }
  }
}
}  // namespace

void World::integrate_first_half() {
  half_kick_particles(particles, particle_split(), step_threads(), 0.5 * settings.dt, true, settings.dt,
                      settings.local_damping, settings.rotation);
  first_half_of_bodies();
}

void World::integrate_second_half() {
  half_kick_particles(particles, particle_split(), step_threads(), 0.5 * settings.dt, false, settings.dt,
                      settings.local_damping, settings.rotation);
  second_half_of_bodies();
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

// What step() does after its forces (the second half kick, the walls' servo, the box's deformation) and then
// what the next step() does before its forces (the first half kick and the drift), in the same order for each
// particle, so with the same results to the bit; the intermediate state is never seen. The pass over the particles
// is the force evaluation's (evaluate_forces runs it in its parallel region, each thread over the particles
// whose sums it completes, as soon as they are complete: no second parallel region, and the next evaluation
// takes the largest displacement from it); the bodies, walls and box follow here.
World::PartPass World::between_steps_pass(bool track_moves) {
  const double h = 0.5 * settings.dt, dt = settings.dt, alpha = settings.local_damping;
  const BoxRemap remap = remap_at(box_deformation_, box, time);
  const bool damping = alpha != 0, deforming = box_deformation_.active();
  // The pass compiled for each case, so that the common one (no damping, no deformation) carries no tests.
  using Part = double (*)(Particles&, double, double, double, const BoxRemap&, const ParticleSplit::Part&,
                          const Vec3*);
  static constexpr Part parts[8] = {
      between_steps_part<false, false, false>, between_steps_part<false, false, true>,
      between_steps_part<false, true, false>,  between_steps_part<false, true, true>,
      between_steps_part<true, false, false>,  between_steps_part<true, false, true>,
      between_steps_part<true, true, false>,   between_steps_part<true, true, true>};
  const Part part = parts[4 * damping + 2 * settings.rotation + deforming];
  return [this, part, h, dt, alpha, remap, track_moves](const ParticleSplit::Part& mine) {
    return part(particles, h, dt, alpha, remap, mine, track_moves ? build_pos_.data() : nullptr);
  };
}

void World::bodies_between_steps() {
  // The bodies as in integrate_second_half, the walls, the box, then as in integrate_first_half. The members'
  // sync after the second half is left out: nothing reads them before the first half's sync overwrites them.
  // The box's remap is the pass's: nothing since has changed the box or the clock.
  second_half_of_bodies();
  update_walls();
  remap_clumps_and_box(clumps, box, remap_at(box_deformation_, box, time));
  ++step_count;
  first_half_of_bodies();
}

void World::step() { advance(1); }

void World::run(uint64_t steps) {
  if (step_count == 0 && !pairs_valid_) {  // first forces, over a step of zero length (no history advanced)
    const double dt = settings.dt;
    settings.dt = 0;
    compute_forces();
    settings.dt = dt;
  }
  advance(steps);
}

void World::advance(uint64_t steps) {
  if (steps == 0) return;
  integrate_first_half();
  // Without clumps every particle's displacement since the pair list's build is known after the pass between
  // steps (members move with their clump, after it).
  // Each evaluation but the last runs the pass between its step and the next.
  const bool track_moves = clumps.empty();
  double moved2 = 0;
  for (uint64_t s = 1; s <= steps; ++s) {
    const bool last = s == steps;
    const PartPass between = last ? PartPass{} : between_steps_pass(track_moves);
    moved2 = evaluate_forces(last ? nullptr : &between, s > 1 && track_moves ? &moved2 : nullptr, s > 1);
    if (!last) bodies_between_steps();
  }
  integrate_second_half();
  update_walls();
  deform_box();
  ++step_count;
}

}  // namespace creepdem
