#include <creepdem/world.hpp>

#include <cmath>

namespace creepdem {

const char* phase_name(int phase) {
  switch (phase) {
    case kAggregate: return "aggregate";
    case kMortar: return "mortar";
    default: return "unknown";
  }
}

int32_t Particles::add_sphere(const Vec3& x, double r, double rho, uint8_t ph, int32_t grp) {
  const double m = rho * 4.0 / 3.0 * M_PI * r * r * r;
  pos.push_back(x);
  vel.push_back(Vec3::Zero());
  force.push_back(Vec3::Zero());
  omega.push_back(Vec3::Zero());
  torque.push_back(Vec3::Zero());
  radius.push_back(r);
  mass.push_back(m);
  inertia.push_back(0.4 * m * r * r);
  phase.push_back(ph);
  group.push_back(grp);
  clump.push_back(-1);
  fixed.push_back(0);
  return static_cast<int32_t>(radius.size() - 1);
}

template <class T> static void compact(std::vector<T>& v, const std::vector<uint8_t>& remove) {
  size_t w = 0;
  for (size_t r = 0; r < v.size(); ++r)
    if (!remove[r]) v[w++] = v[r];
  v.resize(w);
}

std::vector<int32_t> Particles::remove_if(const std::vector<uint8_t>& remove) {
  std::vector<int32_t> map(size(), -1);
  int32_t next = 0;
  for (size_t p = 0; p < size(); ++p)
    if (!remove[p]) map[p] = next++;
  compact(pos, remove), compact(vel, remove), compact(force, remove), compact(omega, remove);
  compact(torque, remove), compact(radius, remove), compact(mass, remove), compact(inertia, remove);
  compact(phase, remove), compact(group, remove), compact(clump, remove), compact(fixed, remove);
  return map;
}

void Particles::clear_forces() {
  for (size_t p = 0; p < size(); ++p) force[p].setZero(), torque[p].setZero();
}

void PairList::resize(size_t n) {
  i.resize(n), j.resize(n);
  for (auto& im : image) im.resize(n);
  flags.resize(n), model.resize(n), param_set.resize(n);
  history.resize(n * history_stride);
  fn.resize(n), fs.resize(n, Vec3::Zero()), normal.resize(n, Vec3::Zero()), overlap.resize(n);
}

uint32_t ContactModel::add_param_set(const std::vector<double>& p) {
  param_table.insert(param_table.end(), p.begin(), p.end());
  return static_cast<uint32_t>(param_table.size() / param_count - 1);
}

}  // namespace creepdem
