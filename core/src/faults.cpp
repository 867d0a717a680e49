#include <creepdem/faults.hpp>
#include <fmt/format.h>

#include <cmath>

namespace creepdem {

std::optional<Fault> FaultMonitor::check(const World& w) {
  const auto& P = w.particles;
  // The likely cause, from the time step against the critical one (a stable step points at a contact law or an
  // input that produced the value, not at the integration).
  const auto cause = [&] {
    const double critical = w.critical_timestep();
    return w.settings.dt > critical
               ? fmt::format("the time step {:.3g} s is above the critical step {:.3g} s", w.settings.dt, critical)
               : fmt::format("the time step {:.3g} s is below the critical {:.3g} s, so a contact law or an input "
                             "produced it",
                             w.settings.dt, critical);
  };
  for (size_t p = 0; p < P.size(); ++p) {
    if (!P.pos[p].allFinite() || !P.vel[p].allFinite() || !P.force[p].allFinite())
      return Fault{fmt::format("particle {} has a non-finite position, velocity or force at step {} (t = {:.6g} s): {}",
                               p, w.step_count, w.time, cause()),
                   int64_t(p), -1};
  }
  const auto& C = w.pairs;
  for (size_t k = 0; k < C.size(); ++k) {
    if (!(C.flags[k] & kActive)) continue;
    const int32_t i = C.i[k], j = C.j[k];
    // Against the mean radius of the pair: a small clump member bonded into a large mortar sphere (quick
    // fidelity: 0.35 mm against 1.5 mm) reaches half its own radius by ordinary creep of its bond.
    const double rmin = j >= 0 ? 0.5 * (P.radius[i] + P.radius[j]) : P.radius[i];
    if (C.overlap[k] > limits_.max_overlap_fraction * rmin)
      return Fault{fmt::format("contact {} ({} {} and {}) overlaps by {:.3g} m = {:.0f}% of the mean radius at step {} "
                               "(limit {:.0f}%): the contacts are too soft for the load or the step is too large",
                               k, j >= 0 ? "particles" : "particle", i,
                               j >= 0 ? std::to_string(j) : fmt::format("wall '{}'", w.walls[-j - 1].name), C.overlap[k],
                               100 * C.overlap[k] / rmin, w.step_count, 100 * limits_.max_overlap_fraction),
                   i, int64_t(k)};
  }
  const double ke = w.kinetic_energy();
  if (!std::isfinite(ke)) return Fault{fmt::format("kinetic energy is not finite at step {}", w.step_count), -1, -1};
  if (last_kinetic_ > limits_.kinetic_floor && ke > limits_.max_kinetic_jump * last_kinetic_ &&
      ke > limits_.kinetic_stored_floor * w.stored_energy()) {
    const double before = last_kinetic_;
    last_kinetic_ = ke;
    return Fault{fmt::format("kinetic energy jumped from {:.3g} J to {:.3g} J (x{:.3g}) by step {}: {}", before, ke,
                             ke / before, w.step_count, cause()),
                 -1, -1};
  }
  last_kinetic_ = ke;
  return std::nullopt;
}

}  // namespace creepdem
