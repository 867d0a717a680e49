// The mortar_fill stage's view of the specimen while it packs: radii it keeps itself (reading them through
// the host's radii() would invalidate the pair list every time), contact statistics from the pair list, and
// stepping at a fraction of the critical time step. Uses the C host API only.
#pragma once

#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace creepdem::specimen {

inline double sphere_volume(double r) { return 4.0 / 3.0 * M_PI * r * r * r; }

struct ContactStats {
  size_t contacts = 0;        // active particle-particle and particle-wall contacts
  double mean_overlap = 0;    // mean of overlap / smaller radius over the active contacts
  double max_overlap = 0;     // largest overlap / smaller radius
  std::vector<int> per_particle;  // active contacts of each particle (walls count)
};

class Packing {
 public:
  // `k_n`: stiffness of the (linear) packing model, to turn normal forces back into overlaps.
  Packing(const StageContext& ctx, double k_n, double dt_factor) : ctx_(ctx), k_n_(k_n), dt_factor_(dt_factor) {
    const size_t n = ctx.api->particle_count(ctx.h);
    const double* r = ctx.api->radii(ctx.h);
    rad.assign(r, r + n);
  }

  std::vector<double> rad;  // radius of every particle, kept in step with the engine by this class

  // Writes rad[from..] into the engine (invalidates its pair list, so call it only when radii change).
  void push_radii(size_t from) {
    double* r = ctx_.api->radii(ctx_.h);
    std::copy(rad.begin() + long(from), rad.end(), r + from);
  }
  // Registers particles added after construction (their radius as given to add_sphere).
  void added(double r) { rad.push_back(r); }

  ContactStats stats(bool per_particle = false) const {
    const size_t np = ctx_.api->pair_count(ctx_.h);  // refreshes the list and the forces
    const int32_t *pi = ctx_.api->pair_i(ctx_.h), *pj = ctx_.api->pair_j(ctx_.h);
    const uint8_t* fl = ctx_.api->pair_flags(ctx_.h);
    const double* fn = ctx_.api->pair_normal_force(ctx_.h);
    ContactStats s;
    if (per_particle) s.per_particle.assign(rad.size(), 0);
    double sum = 0;
    for (size_t k = 0; k < np; ++k) {
      if (!(fl[k] & 1)) continue;
      const double rmin = pj[k] >= 0 ? std::min(rad[pi[k]], rad[pj[k]]) : rad[pi[k]];
      const double ratio = fn[k] / k_n_ / rmin;
      sum += ratio;
      s.max_overlap = std::max(s.max_overlap, ratio);
      ++s.contacts;
      if (per_particle) {
        ++s.per_particle[pi[k]];
        if (pj[k] >= 0) ++s.per_particle[pj[k]];
      }
    }
    s.mean_overlap = s.contacts ? sum / double(s.contacts) : 0.0;
    return s;
  }

  // n steps at dt_factor times the current critical time step.
  void run(uint64_t n) {
    ctx_.check(ctx_.api->set_timestep(ctx_.h, dt_factor_ * ctx_.api->critical_timestep(ctx_.h)), "set_timestep");
    ctx_.run_steps(n);
    steps += n;
  }

  // Removes flagged particles from the engine and from rad.
  void remove(const std::vector<uint8_t>& flags) {
    ctx_.check(ctx_.api->remove_particles(ctx_.h, flags.data()), "remove_particles");
    size_t w = 0;
    for (size_t p = 0; p < rad.size(); ++p)
      if (!flags[p]) rad[w++] = rad[p];
    rad.resize(w);
  }

  double kinetic() const { return ctx_.api->kinetic_energy(ctx_.h); }
  double stored() const { return ctx_.api->stored_energy(ctx_.h); }

  uint64_t steps = 0;

 private:
  const StageContext& ctx_;
  double k_n_, dt_factor_;
};

}  // namespace creepdem::specimen
