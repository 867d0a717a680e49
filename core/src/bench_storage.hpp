// Storage of the engine's arrays, per particle and per candidate pair, as the benchmarks report it.
#pragma once
#include <creepdem/world.hpp>

namespace creepdem::bench {

template <class V> double element_bytes(const V&) { return double(sizeof(typename V::value_type)); }

inline double bytes_per_particle(const World& w) {
  const auto& P = w.particles;
  return element_bytes(P.pos) + element_bytes(P.vel) + element_bytes(P.force) + element_bytes(P.omega) +
         element_bytes(P.torque) + element_bytes(P.radius) + element_bytes(P.mass) + element_bytes(P.inertia) +
         element_bytes(P.phase) + element_bytes(P.group) + element_bytes(P.clump) + element_bytes(P.fixed) +
         sizeof(Vec3) +  // the engine's private copy of positions at the last rebuild (skin check)
         2 * sizeof(uint32_t);  // the force sums' private lists: incidence start, first pair's thread
}

inline double bytes_per_pair(const World& w) {
  const auto& pl = w.pairs;
  return element_bytes(pl.i) + element_bytes(pl.j) + 3 * element_bytes(pl.image[0]) + element_bytes(pl.flags) +
         element_bytes(pl.model) + element_bytes(pl.param_set) + pl.history_stride * element_bytes(pl.history) +
         element_bytes(pl.fn) + element_bytes(pl.fs) + element_bytes(pl.normal) + element_bytes(pl.overlap) +
         2 * sizeof(uint32_t);  // the force sums' private incidence lists: an entry for each side
}

}  // namespace creepdem::bench
