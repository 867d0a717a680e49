// Stage `mortar_fill`: the asphalt mortar (fine aggregate + binder) as spheres of diameter L filling the box
// around the coarse aggregates (paper Sec. 3.1, Fig. 7b-c), to a target porosity, then the paper's
// "elimination of floats".
//
// Porosity is that of the whole specimen before air voids: 1 - (clump union volumes + sphere volumes) / box
// volume, with sphere volumes counted whole (overlaps counted twice, as PFC does). Since the walls stay put,
// the porosity is set by the sphere sizes: diameters are drawn uniform in L (1 +- size_spread) until the
// solid volume reaches (1 - porosity) V_box. The default 0.33 is a little denser than this mixture jams
// (a gentle growth at quick fidelity jammed at porosity 0.349), so the packing ends slightly compressed and
// every load-bearing sphere has real contacts (mean overlap 1-2% of the smaller radius) for the contact
// stages to bond. A target well above jamming would leave most spheres without contacts (floats) and is
// refused.
//
// Method (radius expansion, as PFC's): every sphere is first inserted at initial_radius_fraction of its
// final radius in free space (random positions, no overlap with clumps, walls or other spheres; a sphere
// that finds no room after `attempts` tries is shrunk further), then grows with frictionless `linear`
// contacts on every phase pair and the walls, local damping and viscous normal damping, in updates 50
// steps apart:
//  1. free growth: each sphere grows towards its final radius by at most half its gap to any neighbour plus
//     overlap_step of the smaller radius of the two (its gap to a wall plus overlap_step of its own radius),
//     a gentle push that makes the packing rearrange without burying small clump members; until an update
//     adds less than free_growth_stop of the box volume (the packing has closed up);
//  2. pressing: all spheres go from there to their final radii in press_updates equal steps, each followed
//     by up to press_chunks chunks of 50 steps until the packing is at rest (kinetic energy below
//     kinetic_ratio of the stored elastic energy);
//  3. relaxation: at most relax_steps more steps, until at rest.
// The clumps are free to move and rotate (they must make way when the mortar spheres are larger than the
// gaps, as at quick fidelity). For the packing only, the mortar spheres carry a lowered density when they
// are heavier than the mean clump, so that no body is much slower than the others (numerical and
// quasi-static: the true mortar density is restored at the end).
// Cost: dominated by the engine's pair-list rebuilds (every growth update and whenever a rattling clump
// has moved half the skin); at quick fidelity in the full box about 9000 steps of 60000 spheres.
//
// Floats: a mortar sphere with fewer than min_contacts contacts (walls count) carries no load; it is
// removed, the remaining mortar spheres grow by a common factor to restore the target porosity, and the
// packing relaxes again, up to float_passes times (the last pass only removes).
//
// At the end: true masses, zero velocities of the spheres, local damping back to 0 and the clock at 0 for
// the next stages. Writes "specimen_height" = [z of the top wall].
#include "../stage_clumps/sphere_grid.hpp"
#include "packing.hpp"

#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <vector>

namespace {

using creepdem::number_param;
using creepdem::StageContext;
using creepdem::StageError;
using P3 = std::array<double, 3>;

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

using creepdem::specimen::ContactStats;
using creepdem::specimen::Packing;
using creepdem::specimen::sphere_volume;

// One log line on the state of the packing.
void diagnostics(const StageContext& ctx, const Packing& pk, const char* phase, double solid_fraction) {
  const ContactStats s = pk.stats();
  ctx.log(std::string("mortar_fill ") + phase + ": step " + std::to_string(pk.steps) + ", solid fraction " +
          g(solid_fraction) + ", kinetic " + g(pk.kinetic()) + " J, stored " + g(pk.stored()) + " J, contacts " +
          std::to_string(s.contacts) + ", overlap mean " + g(100 * s.mean_overlap) + "% max " +
          g(100 * s.max_overlap) + "% of the smaller radius, dt " + g(ctx.api->get_timestep(ctx.h)) + " s");
}

struct MortarFill {
  static constexpr const char* name = "mortar_fill";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "mortar spheres by radius expansion to a target porosity; floats eliminated";
  static constexpr const char* reads = "walls,mortar_size,densities";
  static constexpr const char* writes = "mortar,packing";
  static constexpr creepdem_param_spec params[] = {
      number_param("porosity", "1", 0.33, 0.2, 0.9,
                   "target porosity of the specimen before air voids, 1 - solid/box (default: just past jamming)"),
      number_param("size_spread", "1", 0.1, 0.0, 0.5, "mortar diameters uniform in L (1 +- size_spread)"),
      number_param("min_contacts", "1", 3, 0, 12, "a mortar sphere with fewer contacts is a float and is removed"),
      number_param("float_passes", "1", 4, 1, 100, "remove-regrow-relax passes of the float elimination"),
      number_param("initial_radius_fraction", "1", 0.5, 0.01, 1.0, "radius at insertion / final radius"),
      number_param("attempts", "1", 200, 1, 1e7, "random positions tried per sphere and radius at insertion"),
      number_param("k_n", "N/m", 1e6, 1.0, 1e12, "normal stiffness of the packing contacts (numerical only)"),
      number_param("local_damping", "1", 0.7, 0.0, 0.99, "PFC local damping during packing"),
      number_param("contact_damping", "1", 0.5, 0.0, 1.0,
                   "viscous normal damping of the packing contacts, fraction of critical for the mean clump"),
      number_param("dt_factor", "1", 0.5, 0.01, 1.0, "time step / critical time step during packing"),
      number_param("overlap_step", "1", 0.02, 0.0, 0.2,
                   "free growth: overlap an update may add at a contact, / radius (the push that rearranges)"),
      number_param("free_growth_stop", "1", 2e-3, 0.0, 1.0,
                   "free growth ends when an update adds less than this fraction of the box volume"),
      number_param("press_updates", "1", 10, 1, 1e6, "pressing: equal steps from the free-growth radii to the final"),
      number_param("press_chunks", "1", 4, 1, 1e6, "pressing: most chunks of 50 steps after each step"),
      number_param("max_steps", "1", 2e5, 1, 1e10, "most steps of the whole packing before giving up"),
      number_param("relax_steps", "1", 1000, 0, 1e9, "most steps of each relaxation"),
      number_param("kinetic_ratio", "1", 1e-2, 0.0, 1.0,
                   "at rest when kinetic energy < kinetic_ratio * stored elastic energy"),
      number_param("cell_order_from", "1", 20000, 0, 1e12,
                   "mortar spheres from which they go to the engine in cell order, not in the order of insertion "
                   "(a speed-up of large specimens; 0: always)"),
  };

  static void run(StageContext& ctx) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    const auto* api = ctx.api;
    void* h = ctx.h;
    const auto box = ctx.array("box");
    if (box.size() != 3) throw StageError("'box' must hold [lx, ly, lz]");
    const P3 L{box[0], box[1], box[2]};
    const double v_box = L[0] * L[1] * L[2];
    const auto mortar_diameter = ctx.array("mortar_diameter");  // named: GCC 12 warns wrongly on a temporary
    const double dL = mortar_diameter.at(0);
    const auto dens = ctx.array("densities");
    const double rho_a = dens.at(0), rho_m = dens.at(1);
    const double porosity = ctx.number("porosity"), spread = ctx.number("size_spread");
    const int min_contacts = int(ctx.number("min_contacts")), passes = int(ctx.number("float_passes"));
    const double f0 = ctx.number("initial_radius_fraction");
    const auto attempts = uint64_t(ctx.number("attempts"));
    const double k_n = ctx.number("k_n");
    const double overlap_step = ctx.number("overlap_step"), free_stop = ctx.number("free_growth_stop");
    const auto press_updates = uint64_t(ctx.number("press_updates")), press_chunks = uint64_t(ctx.number("press_chunks"));
    const double ke_ratio = ctx.number("kinetic_ratio");
    const auto max_steps = uint64_t(ctx.number("max_steps")), relax_steps = uint64_t(ctx.number("relax_steps"));
    if (api->find_wall(h, "top") < 0) throw StageError("no wall 'top': run the clumps stage first");

    Packing pk(ctx, k_n, ctx.number("dt_factor"));
    // Solid volume already in the box: clumps (engine-integrated mass / density) and free spheres.
    const size_t n_before = api->particle_count(h);
    const size_t clump_count = api->clump_count(h);
    double v_existing = 0, clump_mass = 0;
    {
      const double* m = api->masses(h);
      const int32_t* cl = api->clump_ids(h);
      for (size_t p = 0; p < n_before; ++p) {
        if (cl[p] >= 0) clump_mass += m[p] / api->mass_scale(h);
        else v_existing += sphere_volume(pk.rad[p]);
      }
      v_existing += clump_mass / rho_a;
    }
    const double v_target = (1.0 - porosity) * v_box;
    if (v_target <= v_existing)
      throw StageError("the box is already " + g(100 * v_existing / v_box) + "% solid, more than the target " +
                       g(100 * (1 - porosity)) + "% (porosity " + g(porosity) + ")");

    // Final radii: diameters uniform in L (1 +- spread) until the solid volume is closest to its target.
    std::vector<double> rf;
    double v_new = 0;
    while (true) {
      const double r = 0.5 * dL * (1.0 + spread * (2 * ctx.uniform() - 1));
      const double v = sphere_volume(r);
      if (v_existing + v_new + v - v_target > v_target - v_existing - v_new) break;
      rf.push_back(r);
      v_new += v;
    }
    std::sort(rf.begin(), rf.end(), std::greater<>());  // insert the big ones first

    // Insertion at reduced radii in free space.
    double rmax = f0 * rf.front();
    for (size_t p = 0; p < n_before; ++p) rmax = std::max(rmax, pk.rad[p]);
    creepdem::specimen::SphereGrid grid(L, 2 * rmax);
    {
      const double* x = api->positions(h);
      for (size_t p = 0; p < n_before; ++p) grid.insert({x[3 * p], x[3 * p + 1], x[3 * p + 2]}, pk.rad[p]);
    }
    std::vector<double> r0(rf.size());
    std::vector<P3> x0(rf.size());
    size_t shrunk = 0;
    for (size_t s = 0; s < rf.size(); ++s) {
      double r = f0 * rf[s];
      bool ok = false;
      while (!ok) {
        for (uint64_t a = 0; a < attempts && !ok; ++a) {
          P3 x;
          for (int k = 0; k < 3; ++k) x[k] = r + ctx.uniform() * (L[k] - 2 * r);
          if (!grid.overlaps(x, r)) ok = true, x0[s] = x;
        }
        if (!ok) {
          r *= 0.8, ++shrunk;
          if (r < 0.01 * rf[s])
            throw StageError("no free space for mortar sphere " + std::to_string(s + 1) + " of " +
                             std::to_string(rf.size()) + " even at 1% of its radius: the box is too full");
        }
      }
      r0[s] = r;
      grid.insert(x0[s], r);
      if ((s & 1023) == 0) ctx.progress(0.1 * double(s) / double(rf.size()), "inserting mortar spheres");
    }
    // Into the engine in the order of insertion (largest first, at random places); from cell_order_from spheres
    // on, in cell order instead (sphere_grid.hpp's cell_order; below it the arrays fit the caches anyway, and the
    // specimen stays the one it was before the cell order existed). The final and insertion radii go with their
    // spheres.
    if (double(rf.size()) >= ctx.number("cell_order_from")) {
      const std::vector<size_t> order = creepdem::specimen::cell_order(x0, L, dL);
      std::vector<double> rf_sorted(rf.size()), r0_sorted(rf.size());
      std::vector<P3> x0_sorted(rf.size());
      for (size_t s = 0; s < order.size(); ++s)
        rf_sorted[s] = rf[order[s]], r0_sorted[s] = r0[order[s]], x0_sorted[s] = x0[order[s]];
      rf.swap(rf_sorted), r0.swap(r0_sorted), x0.swap(x0_sorted);
    }
    const auto t_insert = Clock::now();

    // Packing density: no heavier than the mean clump (numerical only, restored at the end). Masses are set
    // from the final radii, so they do not change while the spheres grow.
    double m_mortar_mean = 0;
    for (double r : rf) m_mortar_mean += rho_m * sphere_volume(r);
    m_mortar_mean /= double(rf.size());
    const double m_clump_mean = clump_count ? clump_mass / double(clump_count) : m_mortar_mean;
    const double rho_pack = rho_m * std::min(1.0, m_clump_mean / m_mortar_mean);
    const size_t first = api->particle_count(h);
    for (size_t s = 0; s < rf.size(); ++s) {
      if (api->add_sphere(h, x0[s].data(), rf[s], rho_pack, 1, -1) < 0)
        throw StageError(std::string("add_sphere: ") + api->last_error(h));
      pk.added(r0[s]);
    }
    pk.push_radii(first);

    // Frictionless linear contacts everywhere, local damping.
    // Viscous normal damping at contact_damping of critical for the mean clump: impacts lose energy, so
    // clumps knocked into a pore do not keep flying and spinning (local damping acts only on bodies in contact).
    const double m_ref = std::min(m_clump_mean, rho_pack * sphere_volume(0.5 * dL));
    const double gamma_n = 2.0 * ctx.number("contact_damping") * std::sqrt(k_n / m_ref);
    const int model = ctx.add_contact_model(
        "linear", {{"k_n", k_n}, {"k_s", 0.0}, {"friction", 0.0}, {"gamma_n", gamma_n}, {"limit_damping", 1.0}});
    for (int a = 0; a < 2; ++a) {
      for (int b = a; b < 2; ++b) ctx.check(api->assign_contacts(h, a, b, model, 0), "assign_contacts");
      ctx.check(api->assign_wall_contacts(h, a, model, 0), "assign_wall_contacts");
    }
    ctx.check(api->set_local_damping(h, ctx.number("local_damping")), "set_local_damping");

    const uint64_t chunk = 50;
    const auto mortar_volume = [&] {
      double v = 0;
      for (size_t p = first; p < pk.rad.size(); ++p) v += sphere_volume(pk.rad[p]);
      return v;
    };
    const auto check_budget = [&](const char* what) {
      if (pk.steps > max_steps)
        throw StageError(std::string("the packing did not ") + what + " within max_steps = " +
                         std::to_string(max_steps) + " steps (solid fraction " +
                         g((v_existing + mortar_volume()) / v_box) + " of the target " + g(1 - porosity) +
                         "); the target porosity may be below what these sizes can reach without large overlaps");
    };

    // Growth, phase 1 (free growth): in each update every sphere grows towards its final radius by no more
    // than half its gap to any neighbour plus overlap_step of the smaller radius of the two (or its gap to a
    // wall plus overlap_step of its own): a gentle push that lets the packing rearrange without burying small
    // clump members or putting much energy into the contacts. It ends when an update adds less than
    // free_growth_stop of the box volume: the packing has closed up.
    const double v_mortar_target = v_target - v_existing;
    double v_now = mortar_volume();
    uint64_t updates = 0, chunks = 0;
    while (v_now < v_mortar_target * (1 - 1e-12)) {
      const double* x = api->positions(h);  // (invalidates the pair list, as the radii change anyway)
      double rmax_now = 0;
      for (double r : pk.rad) rmax_now = std::max(rmax_now, r);
      creepdem::specimen::SphereGrid now(L, 2 * rmax_now);
      for (size_t p = 0; p < pk.rad.size(); ++p) now.insert({x[3 * p], x[3 * p + 1], x[3 * p + 2]}, pk.rad[p]);
      for (size_t s = 0; s < rf.size(); ++s) {
        const size_t p = first + s;
        double& r = pk.rad[p];
        if (r >= rf[s]) continue;
        const P3 xp{x[3 * p], x[3 * p + 1], x[3 * p + 2]};
        const double step = rf[s] - r;
        double room = now.growth_room(xp, r, step, overlap_step, int32_t(p));
        for (int k = 0; k < 3; ++k) room = std::min({room, xp[k] - r + overlap_step * r, L[k] - xp[k] - r + overlap_step * r});
        r += std::clamp(room, 0.0, step);
      }
      pk.push_radii(first);
      const double v_before = v_now;
      v_now = mortar_volume(), ++updates;
      pk.run(chunk);
      if (++chunks % 20 == 0) diagnostics(ctx, pk, "free growth", (v_existing + v_now) / v_box);
      check_budget("close up");
      ctx.progress(0.1 + 0.3 * v_now / v_mortar_target, "growing mortar spheres");
      if (v_now - v_before < free_stop * v_box) break;
    }
    const double solid_free = (v_existing + v_now) / v_box;
    diagnostics(ctx, pk, "free growth done", solid_free);

    // Phase 2 (pressing): every sphere goes from where phase 1 left it to its final radius in press_updates
    // equal steps of the growth fraction; after each one the packing runs until it is at rest (kinetic energy
    // below kinetic_ratio of the stored energy) or press_chunks chunks have passed.
    const std::vector<double> r1(pk.rad.begin() + long(first), pk.rad.end());
    for (uint64_t u = 1; u <= press_updates && v_now < v_mortar_target * (1 - 1e-12); ++u) {
      const double f = double(u) / double(press_updates);
      for (size_t s = 0; s < rf.size(); ++s) pk.rad[first + s] = r1[s] + (rf[s] - r1[s]) * f;
      pk.push_radii(first);
      v_now = mortar_volume(), ++updates;
      for (uint64_t c = 0; c < press_chunks; ++c) {
        pk.run(chunk);
        if (++chunks % 20 == 0) diagnostics(ctx, pk, "pressing", (v_existing + v_now) / v_box);
        if (pk.kinetic() <= ke_ratio * pk.stored()) break;
      }
      check_budget("reach the target porosity");
      ctx.progress(0.4 + 0.2 * f, "pressing the packing");
    }
    const auto t_grow = Clock::now();

    // Relaxation until the kinetic energy is small against the stored energy.
    const auto relax = [&](double from, double to) {
      for (uint64_t done = 0; done < relax_steps;) {
        const uint64_t n = std::min(chunk, relax_steps - done);
        pk.run(n);
        done += n;
        if (++chunks % 20 == 0) diagnostics(ctx, pk, "relax", (v_existing + mortar_volume()) / v_box);
        ctx.progress(from + (to - from) * double(done) / double(relax_steps), "relaxing the packing");
        if (pk.kinetic() <= ke_ratio * pk.stored()) break;
      }
    };
    relax(0.6, 0.7);
    const auto t_relax = Clock::now();

    // Elimination of floats: remove, regrow the rest to the target porosity, relax; the last pass only removes.
    size_t floats_removed = 0;
    int passes_used = 0;
    for (int pass = 1; pass <= passes; ++pass) {
      passes_used = pass;
      const ContactStats st = pk.stats(true);
      std::vector<uint8_t> remove(pk.rad.size(), 0);
      size_t floats = 0;
      for (size_t p = first; p < pk.rad.size(); ++p)
        if (st.per_particle[p] < min_contacts) remove[p] = 1, ++floats;
      if (floats == 0) break;
      const size_t mortar_now = pk.rad.size() - first;
      if (floats * 2 > mortar_now)
        throw StageError(std::to_string(floats) + " of " + std::to_string(mortar_now) + " mortar spheres have fewer " +
                         "than " + std::to_string(min_contacts) + " contacts: the packing is not jammed. Lower the " +
                         "target porosity (now " + g(porosity) + ")");
      pk.remove(remove);
      floats_removed += floats;
      if (pass == passes) break;
      const double factor = std::cbrt(v_mortar_target / mortar_volume());
      for (size_t p = first; p < pk.rad.size(); ++p) pk.rad[p] *= factor;
      pk.push_radii(first);
      relax(0.7 + 0.3 * (pass - 1) / passes, 0.7 + 0.3 * pass / passes);
    }
    const auto t_floats = Clock::now();

    // Final state: true masses, spheres at rest, damping off, clock at zero.
    ctx.check(api->set_density(h, rho_m, 1), "set_density");
    {
      double* v = api->velocities(h);
      const int32_t* cl = api->clump_ids(h);
      for (size_t p = 0; p < pk.rad.size(); ++p)
        if (cl[p] < 0) v[3 * p] = v[3 * p + 1] = v[3 * p + 2] = 0;
    }
    ctx.check(api->set_local_damping(h, 0.0), "set_local_damping");
    ctx.check(api->set_time(h, 0.0), "set_time");

    // Measurements.
    const size_t np = pk.rad.size();
    const double porosity_built = 1.0 - (v_existing + mortar_volume()) / v_box;
    const ContactStats st = pk.stats(true);
    double z_sum = 0;
    size_t low = 0;
    for (size_t p = first; p < np; ++p) z_sum += st.per_particle[p], low += st.per_particle[p] < min_contacts;
    std::vector<int> clump_contacts(clump_count, 0);
    const int32_t* cl = api->clump_ids(h);
    for (size_t p = 0; p < np; ++p)
      if (cl[p] >= 0) clump_contacts[cl[p]] += st.per_particle[p];
    const size_t loose_clumps = size_t(std::count(clump_contacts.begin(), clump_contacts.end(), 0));
    creepdem_wall_state top{};
    ctx.check(api->get_wall(h, api->find_wall(h, "top"), &top), "get_wall");
    ctx.set_array("specimen_height", {top.point[2]});

    ctx.set_result("mortar_count", double(np - first));
    ctx.set_result("particle_count", double(np));
    ctx.set_result("porosity_target", porosity);
    ctx.set_result("porosity", porosity_built);
    ctx.set_result("floats_removed", double(floats_removed));
    ctx.set_result("float_passes", double(passes_used));
    ctx.set_result("mortar_below_min_contacts", double(low));
    ctx.set_result("mortar_coordination_mean", np > first ? z_sum / double(np - first) : 0.0);
    ctx.set_result("overlap_mean_over_radius", st.mean_overlap);
    ctx.set_result("overlap_max_over_radius", st.max_overlap);
    ctx.set_result("clumps_without_contacts", double(loose_clumps));
    ctx.set_result("packing_steps", double(pk.steps));
    const auto sec = [](auto a, auto b) { return g(std::chrono::duration<double>(b - a).count()); };
    ctx.log("mortar_fill: " + std::to_string(np - first) + " mortar spheres (" + std::to_string(shrunk) +
            " shrinks at insertion), porosity " + g(porosity_built) + ", " + std::to_string(floats_removed) +
            " floats removed, " + std::to_string(pk.steps) + " steps, " + std::to_string(updates) +
            " growth updates; insert " + sec(t0, t_insert) + " s, growth " + sec(t_insert, t_grow) + " s, relax " +
            sec(t_grow, t_relax) + " s, floats " + sec(t_relax, t_floats) + " s");
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(MortarFill)
