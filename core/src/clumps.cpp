// Rigid clumps: members' forces summed onto the body, the body integrated with a quaternion, and the
// members placed back from the body pose. Rotation uses Euler's equations in the principal frame.
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>

#include <Eigen/Eigenvalues>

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
  auto& P = particles;
  for (auto& c : clumps) {
    c.force.setZero(), c.torque.setZero();
    for (int32_t m : c.members) {
      c.force += P.force[m];
      c.torque += P.torque[m] + (P.pos[m] - c.pos).cross(P.force[m]);
    }
  }
}

void World::integrate_clump_rotations(double h, bool drift) {
  const double alpha = settings.local_damping;
  for (auto& c : clumps) {
    const Mat3 R = c.orientation.toRotationMatrix();
    Vec3 wb = R.transpose() * c.omega;
    Vec3 tb = R.transpose() * c.torque;
    if (alpha > 0)
      for (int d = 0; d < 3; ++d) tb[d] -= alpha * std::abs(tb[d]) * (wb[d] > 0 ? 1 : (wb[d] < 0 ? -1 : 0));
    const Vec3& I = c.inertia_principal;
    // Euler's equations: I dw/dt = t - w x (I w), explicit over the half step.
    const Vec3 gyro = wb.cross(I.cwiseProduct(wb));
    for (int d = 0; d < 3; ++d) wb[d] += h * (tb[d] - gyro[d]) / I[d];
    c.omega = R * wb;
    if (drift) {
      const double angle = wb.norm() * 2 * h;
      if (angle > 0) {
        const Quat dq(Eigen::AngleAxisd(angle, wb.normalized()));
        c.orientation = (c.orientation * dq).normalized();
      }
    }
  }
}

void World::sync_clump_members() {
  auto& P = particles;
  for (const auto& c : clumps) {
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
