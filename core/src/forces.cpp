// The force loop: for every pair in the list, contact geometry and relative motion, the contact law
// (a plugin, called through its C table), and the forces and torques on both sides.
// Pass 1 (parallel) computes each pair's force into the pair list; pass 2 (serial, deterministic order)
// adds them to particles and walls.
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>

#include <cmath>

namespace creepdem {

namespace {
// Keeps a tangent history vector in the current tangent plane with its length unchanged: the contact
// frame has rotated, the stored shear has not changed (objectivity under rigid rotation).
inline void rotate_into_plane(double* h, const Vec3& n) {
  Vec3 v(h[0], h[1], h[2]);
  const double len2 = v.squaredNorm();
  if (len2 == 0) return;
  v -= v.dot(n) * n;
  const double now2 = v.squaredNorm();
  if (now2 > 0) v *= std::sqrt(len2 / now2);
  h[0] = v[0], h[1] = v[1], h[2] = v[2];
}
}  // namespace

void World::compute_forces() {
  auto& P = particles;
  if (needs_rebuild()) rebuild_pairs();
  P.clear_forces();
  for (auto& w : walls) w.force.setZero(), w.stiffness = 0;
  for (auto& c : clumps) c.force.setZero(), c.torque.setZero();

  const Vec3 L = box.length();
  const size_t np = pairs.size();
  const int H = pairs.history_stride;
  int unassigned = 0;  // first unassigned pair index + 1

#pragma omp parallel for schedule(static)
  for (size_t k = 0; k < np; ++k) {
    const int32_t i = pairs.i[k], j = pairs.j[k];
    const bool wall = j < 0;
    const Vec3& xi = P.pos[i];
    Vec3 n;
    double dist, rj, overlap;
    if (!wall) {
      Vec3 d = P.pos[j] - xi;
      if (box.enabled) d += Vec3(pairs.image[0][k] * L[0], pairs.image[1][k] * L[1], pairs.image[2][k] * L[2]);
      dist = d.norm();
      rj = P.radius[j];
      overlap = P.radius[i] + rj - dist;
      n = dist > 0 ? Vec3(d / dist) : Vec3::UnitZ();
    } else {
      const Wall& w = walls[-j - 1];
      dist = (xi - w.point).dot(w.normal);
      rj = 0;
      overlap = P.radius[i] - dist;
      n = -w.normal;
    }
    uint8_t& flags = pairs.flags[k];
    if (overlap <= 0 && !(flags & kBonded)) {
      if (flags & kActive) {  // the contact has ended: forget its history
        flags = 0;
        std::fill_n(pairs.history.data() + k * H, H, 0.0);
      }
      pairs.fn[k] = 0, pairs.fs[k].setZero();
      continue;
    }
    const double ai = P.radius[i] - 0.5 * overlap;  // lever arms to the contact point
    const double aj = rj - 0.5 * overlap;
    Vec3 vrel;
    double mi = P.clump[i] >= 0 ? clumps[P.clump[i]].mass : P.mass[i];
    double meff;
    if (!wall) {
      const double mj = P.clump[j] >= 0 ? clumps[P.clump[j]].mass : P.mass[j];
      meff = mi * mj / (mi + mj);
      vrel = (P.vel[j] + P.omega[j].cross(-aj * n)) - (P.vel[i] + P.omega[i].cross(ai * n));
    } else {
      meff = mi;
      vrel = walls[-j - 1].velocity - (P.vel[i] + P.omega[i].cross(ai * n));
    }
    const double vn = vrel.dot(n);
    const Vec3 vt = vrel - vn * n;

    creepdem_contact_input in;
    in.dt = settings.dt;
    in.overlap = overlap;
    in.overlap_rate = -vn;
    in.normal[0] = n[0], in.normal[1] = n[1], in.normal[2] = n[2];
    in.shear_velocity[0] = vt[0], in.shear_velocity[1] = vt[1], in.shear_velocity[2] = vt[2];
    in.radius_i = P.radius[i];
    in.radius_j = rj;
    in.mass_eff = meff;
    in.bonded = (flags & kBonded) ? 1 : 0;
    in.phase_pair = wall ? 100 + P.phase[i] : P.phase[i] * kPhaseCount + P.phase[j];

    double* h = pairs.history.data() + k * H;
    if (!(flags & kActive)) {
      const ContactAssignment& a = wall ? wall_assign[P.phase[i]] : particle_assign[P.phase[i]][P.phase[j]];
      if (a.model < 0) {
#pragma omp atomic write
        unassigned = int(k) + 1;
        continue;
      }
      pairs.model[k] = uint16_t(a.model);
      pairs.param_set[k] = a.param_set;
      std::fill_n(h, H, 0.0);
      const ContactModel& m = models[a.model];
      m.info->contact->init_history(m.params(a.param_set), &in, h);
      flags |= kActive;
    }
    const ContactModel& m = models[pairs.model[k]];
    for (int off : m.tangent_slots) rotate_into_plane(h + off, n);
    creepdem_contact_output out{};
    m.info->contact->compute(m.params(pairs.param_set[k]), &in, h, &out);
    if (out.status == 1) {  // the bond broke: the pair continues as an ordinary, unbonded candidate
      flags = 0;
      std::fill_n(h, H, 0.0);
      pairs.fn[k] = 0, pairs.fs[k].setZero();
      continue;
    }
    Vec3 fs(out.shear_force[0], out.shear_force[1], out.shear_force[2]);
    fs -= fs.dot(n) * n;
    pairs.fn[k] = out.normal_force;
    pairs.overlap[k] = overlap;
    pairs.fs[k] = fs;
    pairs.normal[k] = n;
  }
  if (unassigned) {
    const size_t k = size_t(unassigned - 1);
    const int32_t i = pairs.i[k], j = pairs.j[k];
    throw Error(j < 0 ? fmt::format("no contact model assigned for {} particles against walls (particle {}, wall '{}')",
                                    phase_name(P.phase[i]), i, walls[-j - 1].name)
                      : fmt::format("no contact model assigned for {}-{} contacts (particles {} and {})",
                                    phase_name(P.phase[i]), phase_name(P.phase[j]), i, j));
  }

  // Pass 2: apply. Force on i: -fn n + fs; on j the opposite. Torques about each centre.
  for (size_t k = 0; k < np; ++k) {
    if (!(pairs.flags[k] & kActive)) continue;
    const int32_t i = pairs.i[k], j = pairs.j[k];
    const Vec3& n = pairs.normal[k];
    const Vec3 fi = -pairs.fn[k] * n + pairs.fs[k];
    // Lever arms: the radius less half the overlap, as in the relative velocity (energy-consistent).
    const double half = 0.5 * pairs.overlap[k];
    const double ai = P.radius[i] - half;
    if (j >= 0) {
      P.force[i] += fi;
      P.force[j] -= fi;
      P.torque[i] += (ai * n).cross(pairs.fs[k]);
      P.torque[j] += ((P.radius[j] - half) * n).cross(pairs.fs[k]);
    } else {
      Wall& w = walls[-j - 1];
      P.force[i] += fi;
      P.torque[i] += (ai * n).cross(pairs.fs[k]);
      w.force -= fi;
      w.stiffness += models[pairs.model[k]].kn0;
    }
  }
  if (settings.gravity.squaredNorm() > 0)
    for (size_t p = 0; p < P.size(); ++p) P.force[p] += P.mass[p] * settings.gravity;
  accumulate_clump_forces();
}

}  // namespace creepdem
