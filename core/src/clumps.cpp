// Rigid clumps: members' forces summed onto the body, the body integrated with a quaternion, and the
// members placed back from the body pose. Rotation: a symplectic splitting of the free rotor (below).
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>

#include "small_angle.hpp"

namespace creepdem {

int World::add_clump(const std::vector<int32_t>& members, double density, int voxel_cells) {
  auto& P = particles;
  if (members.empty()) throw Error("add_clump: a clump needs at least one member");
  std::vector<Vec3> c;
  std::vector<double> r;
  for (int32_t m : members) {
    if (m < 0 || size_t(m) >= P.size()) throw Error(fmt::format("add_clump: no particle {}", m));
    if (P.clump[m] >= 0) throw Error(fmt::format("add_clump: particle {} already belongs to clump {}", m, P.clump[m]));
    c.push_back(P.pos[m]);
    r.push_back(P.radius[m]);
  }
  const MassProperties mp = union_mass_properties(c, r, density, voxel_cells);
  Eigen::SelfAdjointEigenSolver<Mat3> eig(mp.inertia);
  Mat3 R = eig.eigenvectors();  // columns: principal axes in world frame
  if (R.determinant() < 0) R.col(2) *= -1;
  Clump cl;
  cl.members = members;
  cl.pos = mp.centre;
  cl.mass = mp.mass;
  cl.inertia_principal = eig.eigenvalues();
  cl.orientation = Quat(R);
  cl.orientation.normalize();
  Vec3 v = Vec3::Zero();
  for (int32_t m : members) v += P.vel[m] * P.mass[m];
  double msum = 0;
  for (int32_t m : members) msum += P.mass[m];
  cl.vel = v / msum;
  const int id = int(clumps.size());
  for (int32_t m : members) {
    cl.body_offsets.push_back(R.transpose() * (P.pos[m] - mp.centre));
    P.clump[m] = id;
    // Members keep their own radius for contact; mass lives on the body. Give members the body's mass
    // share so that per-particle diagnostics remain meaningful.
    P.mass[m] = mp.mass / members.size();
  }
  clumps.push_back(std::move(cl));
  sync_clump_members();
  invalidate_pairs();
  return id;
}

void World::accumulate_clump_forces() {
  if (clumps.empty()) return;  // here and below: no thread team for no work (a team costs microseconds a step)
  auto& P = particles;
  const Vec3 g = settings.gravity;
  // Every loop over clumps here is parallel: a clump's members are its own, so each clump's result is the
  // same whatever the thread count.
#pragma omp parallel for schedule(static) num_threads(step_threads())
  for (size_t k = 0; k < clumps.size(); ++k) {
    Clump& c = clumps[k];
    c.force.setZero(), c.torque.setZero();
    for (int32_t m : c.members) {
      c.force += P.force[m];
      // Gravity acts at the centre of mass and has no moment about it. compute_forces() adds each member's
      // share m_member g to its force, and the members' mean position is not the centre of mass (unequal
      // radii, overlaps), so that share is left out of the lever-arm sum.
      c.torque += P.torque[m] + (P.pos[m] - c.pos).cross(P.force[m] - P.mass[m] * g);
    }
  }
}

namespace {
// Free rotation of a rigid body about its body axis k for time tau (one exactly solvable piece of the
// free-rotor Hamiltonian T = sum_k L_k^2 / 2 I_k): the body turns by L_k / I_k tau about e_k, its
// body-frame angular momentum turns the opposite way, and the world-frame momentum does not change.
// The turn's cos and sin by the small-angle series (small_angle.hpp) and written out for the one axis, not
// Eigen's angle-axis, which takes libm's sincos twice a turn (~8% of a preparation on two threads, a tenth of an
// explicit creep run). Not done before 2026-12-25 because it moves every packing to another realisation at round-off;
// the lanes path of the force loop did that anyway (bench/README.md, "The contact law on arrays").
void rotate_about_body_axis(int k, double tau, const Vec3& I, Quat& q, Vec3& Lb) {
  const double angle = Lb[k] / I[k] * tau;
  if (angle == 0) return;
  double ch, sh, c, s;
  small_angle_cos_sin(0.5 * angle, ch, sh);
  small_angle_cos_sin(angle, c, s);
  Quat turn(ch, 0, 0, 0);  // (cos a/2, sin a/2 e_k)
  turn.vec()[k] = sh;
  q = q * turn;
  // The body-frame momentum turned by -angle about e_k: (a, b) the other two axes in cyclic order.
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double la = Lb[a], lb = Lb[b];
  Lb[a] = c * la + s * lb;
  Lb[b] = c * lb - s * la;
}
}  // namespace

// Rotations in velocity-Verlet form (kick h, drift 2h, kick h), as LAMMPS' fix rigid/nve (NO_SQUISH,
// Miller et al. 2002): the torque kicks the world-frame angular momentum L, and the drift is the symmetric
// splitting of the free rotor, rotations about body axes 3, 2, 1, 2, 3 (Dullweber, Leimkuhler and
// McLachlan 1997). Each piece conserves L exactly and the whole step is symplectic and time-reversible,
// so a free body keeps L to round-off and its energy within O(dt^2) with no drift, where an explicit
// Euler-equation update drifts steadily. The state stays c.omega (world frame); L = R I R^T omega.
void World::integrate_clump_rotations(double h, bool drift) {
  if (clumps.empty()) return;
  const double alpha = settings.local_damping;
#pragma omp parallel for schedule(static) num_threads(step_threads())
  for (size_t k = 0; k < clumps.size(); ++k) {
    Clump& c = clumps[k];
    const Vec3& I = c.inertia_principal;
    const Mat3 R = c.orientation.toRotationMatrix();
    Vec3 Lb = I.cwiseProduct(R.transpose() * c.omega);  // body-frame angular momentum
    Vec3 tb = R.transpose() * c.torque;
    if (alpha > 0) {  // PFC local damping, per body axis against the body's angular velocity
      const Vec3 wb = Lb.cwiseQuotient(I);
      for (int d = 0; d < 3; ++d) tb[d] -= alpha * std::abs(tb[d]) * (wb[d] > 0 ? 1 : (wb[d] < 0 ? -1 : 0));
    }
    Lb += h * tb;
    if (drift) {
      Quat q = c.orientation;
      const double dt = 2 * h;  // drift durations dt/2, dt/2, dt, dt/2, dt/2
      rotate_about_body_axis(2, h, I, q, Lb);
      rotate_about_body_axis(1, h, I, q, Lb);
      rotate_about_body_axis(0, dt, I, q, Lb);
      rotate_about_body_axis(1, h, I, q, Lb);
      rotate_about_body_axis(2, h, I, q, Lb);
      c.orientation = q.normalized();
    }
    c.omega = c.orientation.toRotationMatrix() * Lb.cwiseQuotient(I);
  }
}

void World::stop_clumps() {
  for (auto& c : clumps) c.vel.setZero(), c.omega.setZero();
  sync_clump_members();
}

void World::sync_clump_members() {
  if (clumps.empty()) return;
  auto& P = particles;
#pragma omp parallel for schedule(static) num_threads(step_threads())
  for (size_t n = 0; n < clumps.size(); ++n) {
    const Clump& c = clumps[n];
    const Mat3 R = c.orientation.toRotationMatrix();
    for (size_t k = 0; k < c.members.size(); ++k) {
      const int32_t m = c.members[k];
      const Vec3 arm = R * c.body_offsets[k];
      P.pos[m] = c.pos + arm;
      P.vel[m] = c.vel + c.omega.cross(arm);
      P.omega[m] = c.omega;
    }
  }
}

}  // namespace creepdem
