// Model registration, bonding, time-step estimates and diagnostics of a World.
#include <creepdem/errors.hpp>
#include <creepdem/world.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace creepdem {

int World::add_model(const creepdem_plugin_info* info, const std::vector<double>& params) {
  if (!info || info->kind != CREEPDEM_KIND_CONTACT) throw Error("add_model: not a contact plugin");
  if (int(params.size()) != info->param_count)
    throw Error(fmt::format("add_model: plugin '{}' takes {} parameters, got {}", info->name, info->param_count,
                            params.size()));
  ContactModel m;
  m.name = info->name;
  m.info = info;
  m.param_count = info->param_count;
  int offset = 0;
  for (int s = 0; s < info->contact->history_slot_count; ++s) {
    if (info->contact->history_slots[s].kind == CREEPDEM_HISTORY_TANGENT_VECTOR) {
      m.tangent_slots.push_back(offset);
      offset += 3;
    } else {
      offset += 1;
    }
  }
  m.history_size = offset;
  // The batched call exists from ABI 1.1 on; an older plugin's table ends before it.
  m.compute_batch = info->abi_minor >= 1 ? info->contact->compute_batch : nullptr;
  m.compute_lanes = info->abi_minor >= 2 ? info->contact->compute_lanes : nullptr;
  if (m.param_count == 0) m.param_table.clear();
  m.param_table = params;
  info->contact->stiffness(params.data(), &m.kn0, &m.ks0);
  // Widen the per-pair history if this model keeps more than the current stride.
  if (m.history_size > pairs.history_stride) {
    const int old = pairs.history_stride, now = m.history_size;
    std::vector<double> h(pairs.size() * now, 0.0);
    for (size_t k = 0; k < pairs.size(); ++k)
      std::copy_n(pairs.history.begin() + k * old, old, h.begin() + k * now);
    pairs.history.swap(h);
    pairs.history_stride = now;
  }
  models.push_back(std::move(m));
  return int(models.size() - 1);
}

void World::assign(int a, int b, int model, uint32_t set) {
  if (a < 0 || a >= kPhaseCount || b < 0 || b >= kPhaseCount) throw Error("assign: unknown phase");
  particle_assign[a][b] = particle_assign[b][a] = {model, set};
}

void World::assign_wall(int phase, int model, uint32_t set) {
  if (phase < 0 || phase >= kPhaseCount) throw Error("assign_wall: unknown phase");
  wall_assign[phase] = {model, set};
}

// A force pass of zero length: current geometry and contacts, no history moved forward in time.
static void refresh_contacts(World& w) {
  const double dt = w.settings.dt;
  w.settings.dt = 0;
  w.compute_forces();
  w.settings.dt = dt;
}

size_t World::bond_current_contacts() {
  refresh_contacts(*this);
  size_t n = 0;
  for (size_t k = 0; k < pairs.size(); ++k)
    if ((pairs.flags[k] & kActive) && pairs.j[k] >= 0) {
      pairs.flags[k] |= kBonded;
      ++n;
    }
  return n;
}

void World::reassign_contact_models() {
  // Dropping the active flag makes the next force pass re-create each contact with the current
  // assignment and a fresh history (bonded flags are kept).
  for (size_t k = 0; k < pairs.size(); ++k) {
    pairs.flags[k] &= uint8_t(~kActive);
    std::fill_n(pairs.history.begin() + k * pairs.history_stride, pairs.history_stride, 0.0);
  }
}

double World::critical_timestep() const {
  const auto& P = particles;
  std::vector<double> ksum(P.size(), 0.0);
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (!(pairs.flags[k] & kActive)) continue;
    const double kn = models[pairs.model[k]].kn0, ks = models[pairs.model[k]].ks0;
    const double kk = std::max(kn, ks);
    ksum[pairs.i[k]] += kk;
    if (pairs.j[k] >= 0) ksum[pairs.j[k]] += kk;
  }
  double kmax_model = 0;
  for (const auto& m : models) kmax_model = std::max({kmax_model, m.kn0, m.ks0});
  double dt = HUGE_VAL;
  // Clumps: body mass against the stiffness summed over all members.
  std::vector<double> clump_k(clumps.size(), 0.0);
  for (size_t p = 0; p < P.size(); ++p)
    if (P.clump[p] >= 0) clump_k[P.clump[p]] += ksum[p];
  for (size_t p = 0; p < P.size(); ++p) {
    if (P.clump[p] >= 0) continue;
    const double k = ksum[p] > 0 ? ksum[p] : kmax_model;
    if (k > 0) dt = std::min(dt, std::sqrt(P.mass[p] / k));
  }
  for (size_t c = 0; c < clumps.size(); ++c) {
    const double k = clump_k[c] > 0 ? clump_k[c] : kmax_model;
    if (k > 0) dt = std::min(dt, std::sqrt(clumps[c].mass / k));
  }
  return dt;
}

void World::scale_masses(double factor) {
  if (!(factor > 0) || !std::isfinite(factor)) throw Error(fmt::format("scale_masses: factor {} must be > 0", factor));
  auto& P = particles;
  for (size_t p = 0; p < P.size(); ++p) P.mass[p] *= factor, P.inertia[p] *= factor;
  for (auto& c : clumps) c.mass *= factor, c.inertia_principal *= factor;
  settings.mass_scale *= factor;
}

void World::remove_particles(const std::vector<uint8_t>& remove) {
  if (remove.size() != particles.size()) throw Error("remove_particles: flag array has the wrong size");
  for (size_t p = 0; p < remove.size(); ++p)
    if (remove[p] && particles.clump[p] >= 0)
      throw Error(fmt::format("remove_particles: particle {} is a member of clump {}; remove whole clumps instead",
                              p, particles.clump[p]));
  const auto map = particles.remove_if(remove);
  for (auto& c : clumps)
    for (auto& m : c.members) m = map[m];
  // Remap the pair list; drop pairs with a removed particle.
  PairList kept;
  kept.history_stride = pairs.history_stride;
  std::vector<size_t> keep;
  for (size_t k = 0; k < pairs.size(); ++k)
    if (map[pairs.i[k]] >= 0 && (pairs.j[k] < 0 || map[pairs.j[k]] >= 0)) keep.push_back(k);
  kept.resize(keep.size());
  const int H = pairs.history_stride;
  for (size_t n = 0; n < keep.size(); ++n) {
    const size_t k = keep[n];
    kept.i[n] = map[pairs.i[k]];
    kept.j[n] = pairs.j[k] < 0 ? pairs.j[k] : map[pairs.j[k]];
    for (int d = 0; d < 3; ++d) kept.image[d][n] = pairs.image[d][k];
    kept.flags[n] = pairs.flags[k], kept.model[n] = pairs.model[k], kept.param_set[n] = pairs.param_set[k];
    std::copy_n(pairs.history.begin() + k * H, H, kept.history.begin() + n * H);
    kept.fn[n] = pairs.fn[k], kept.fs[n] = pairs.fs[k], kept.normal[n] = pairs.normal[k];
    kept.overlap[n] = pairs.overlap[k];
  }
  pairs = std::move(kept);
  incidence_valid_ = false;
  // Index order is preserved by compaction, so the list stays sorted; positions need a fresh reference.
  build_pos_ = particles.pos;
}

size_t World::active_contacts() const {
  return size_t(std::count_if(pairs.flags.begin(), pairs.flags.end(), [](uint8_t f) { return f & kActive; }));
}

size_t World::active_particle_contacts() const {
  size_t n = 0;
  for (size_t k = 0; k < pairs.size(); ++k) n += (pairs.flags[k] & kActive) && pairs.j[k] >= 0;
  return n;
}

double World::kinetic_energy() const {
  const auto& P = particles;
  double e = 0;
  for (size_t p = 0; p < P.size(); ++p) {
    if (P.clump[p] >= 0) continue;
    e += 0.5 * P.mass[p] * P.vel[p].squaredNorm() + 0.5 * P.inertia[p] * P.omega[p].squaredNorm();
  }
  for (const auto& c : clumps) {
    const Vec3 wb = c.orientation.toRotationMatrix().transpose() * c.omega;
    e += 0.5 * c.mass * c.vel.squaredNorm() + 0.5 * wb.dot(c.inertia_principal.cwiseProduct(wb));
  }
  return e;
}

double World::stored_energy() const {
  double e = 0;
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (!(pairs.flags[k] & kActive)) continue;
    const ContactModel& m = models[pairs.model[k]];
    if (!m.info->contact->stored_energy) continue;
    creepdem_contact_input in{};
    in.dt = settings.dt;
    in.overlap = pairs.overlap[k];
    for (int d = 0; d < 3; ++d) in.normal[d] = pairs.normal[k][d];
    in.bonded = (pairs.flags[k] & kBonded) ? 1 : 0;
    e += m.info->contact->stored_energy(m.params(pairs.param_set[k]), &in,
                                        pairs.history.data() + k * pairs.history_stride);
  }
  return e;
}

Mat3 World::virial_stress(double volume) const {
  const auto& P = particles;
  Mat3 s = Mat3::Zero();
  for (size_t k = 0; k < pairs.size(); ++k) {
    if (!(pairs.flags[k] & kActive) || pairs.j[k] < 0) continue;
    const int32_t i = pairs.i[k], j = pairs.j[k];
    // The branch vector i -> j at the last force evaluation (what its forces were computed at; positions may
    // have moved since, with a deforming box), from its normal and overlap.
    const Vec3 d = (P.radius[i] + P.radius[j] - pairs.overlap[k]) * pairs.normal[k];
    const Vec3 fj = pairs.fn[k] * pairs.normal[k] - pairs.fs[k];  // force on j
    s += fj * d.transpose();
  }
  for (size_t p = 0; p < P.size(); ++p) s += P.mass[p] * P.vel[p] * P.vel[p].transpose();
  return s / volume;
}

}  // namespace creepdem
