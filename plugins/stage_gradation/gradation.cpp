// Stage `gradation`: the mix design of the digital specimen (paper Sec. 1.1, Table 1, Sec. 2.2, Sec. 3.1).
//
// From the box, the gradation table, the binder/aggregate mass ratio, the densities and the target air voids
// it works out how much aggregate the box holds, draws the volume-equivalent diameters of the coarse
// aggregates (the band coarse_min..coarse_max, 1.18-2.36 mm in the paper, which become irregular clumps) and
// lumps everything finer together with the binder into the mortar phase.
//
//   aggregate mass A:  A / rho_agg + r A / rho_binder = (1 - air_voids) V_box   (r = binder/aggregate mass)
//   coarse mass      = A (P(coarse_max) - P(coarse_min)),  fine aggregate = A P(coarse_min)
//   mortar density   = (fine aggregate + binder mass) / (their volume)
// P is the passing fraction of the table. Within 1.18-2.36 mm Table 1 has no sieve, so the mass is taken as
// uniform in log d there (coarse_sizes.hpp); with more sieves in the coarse range each band is honoured.
//
// Assumptions (the paper does not state them): aggregate density 2700 kg/m^3 (limestone); binder density
// 1030 kg/m^3 (70-penetration bitumen); target air voids 0.04; the 1% rubber crumb and 0.7% TCA additives
// are not modelled. All parameters are SI except the sieve table, whose sizes are in mm (see sieve_table.hpp).
// Quick fidelity does not shrink the box: it uses a coarser mortar sphere (mortar_diameter 3-4 mm) in the
// same 40 x 40 x 80 mm specimen, so the coarse aggregates are always the real ones.
//
// Blackboard (all SI): box = [lx, ly, lz]; coarse_diameters = [d...]; mortar_diameter = [L];
// densities = [rho_aggregate, rho_mortar]; aggregate_mass_fractions = [size_1, passing_1, size_2, ...]
// (the table it aimed at, sizes in m increasing, passing as fractions); coarse_range = [d_min, d_max];
// mortar_fine_fraction = [fine aggregate mass / mortar mass]; air_voids_target = [fraction of the box].
#include "coarse_sizes.hpp"
#include "sieve_table.hpp"

#include <creepdem/stage_helper.hpp>

#include <cmath>
#include <string>

namespace {

using creepdem::number_param;
using creepdem::text_param;

constexpr const char* kTable1 = "2.36:100,1.18:78.1,0.6:49.1,0.3:38.3,0.15:27.5,0.075:16.9";

struct Gradation {
  static constexpr const char* name = "gradation";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "mix design: coarse aggregate sizes by mass from the gradation, mortar density";
  static constexpr const char* reads = "";
  static constexpr const char* writes = "box,coarse_sizes,mortar_size,densities";
  static constexpr creepdem_param_spec params[] = {
      text_param("sieves", kTable1,
                 "gradation as 'size_mm:passing_percent,...' (sizes in MILLIMETRES, the one non-SI input; "
                 "default Table 1 of the paper)"),
      number_param("lx", "m", 0.04, 1e-4, 10.0, "specimen width (x)"),
      number_param("ly", "m", 0.04, 1e-4, 10.0, "specimen depth (y)"),
      number_param("lz", "m", 0.08, 1e-4, 10.0, "specimen height (z, the loading axis)"),
      number_param("binder_aggregate_ratio", "1", 0.081, 0.0, 1.0, "binder mass / aggregate mass (paper: 8.1%)"),
      number_param("rho_aggregate", "kg/m^3", 2700.0, 100.0, 20000.0,
                   "aggregate density (assumption: limestone, 2700)"),
      number_param("rho_binder", "kg/m^3", 1030.0, 100.0, 20000.0, "binder density (assumption: bitumen, 1030)"),
      number_param("air_voids", "1", 0.04, 0.0, 0.5,
                   "target air voids, fraction of the box volume (assumption: the paper does not state it)"),
      number_param("mortar_diameter", "m", 1e-3, 1e-5, 0.05,
                   "mortar sphere diameter, the paper's L (1 mm; quick fidelity 3-4 mm in the same box)"),
      number_param("coarse_min", "m", 1.18e-3, 1e-6, 1.0, "smallest coarse aggregate (modelled as clumps)"),
      number_param("coarse_max", "m", 2.36e-3, 1e-6, 1.0, "largest coarse aggregate"),
  };

  static void run(creepdem::StageContext& ctx) {
    using namespace creepdem::specimen;
    SieveTable table;
    try {
      table = parse_sieve_table(ctx.text("sieves"));
    } catch (const std::exception& e) {
      throw creepdem::StageError(std::string("parameter 'sieves': ") + e.what());
    }
    const double lx = ctx.number("lx"), ly = ctx.number("ly"), lz = ctx.number("lz");
    const double ratio = ctx.number("binder_aggregate_ratio");
    const double rho_a = ctx.number("rho_aggregate"), rho_b = ctx.number("rho_binder");
    const double air = ctx.number("air_voids"), L = ctx.number("mortar_diameter");
    const double dmin = ctx.number("coarse_min"), dmax = ctx.number("coarse_max");
    const auto mm = [](double m) { return detail::g(m * 1e3) + " mm"; };
    if (!(dmax > dmin))
      throw creepdem::StageError("coarse_max (" + mm(dmax) + ") must be larger than coarse_min (" + mm(dmin) + ")");
    if (dmin < table.smallest() || dmax > table.largest())
      throw creepdem::StageError("the coarse range " + mm(dmin) + " - " + mm(dmax) +
                                 " must lie within the sieve table (" + mm(table.smallest()) + " - " +
                                 mm(table.largest()) + ")");
    if (table.passing(dmax) < 1.0 - 1e-12)
      throw creepdem::StageError(detail::g(100 * (1 - table.passing(dmax))) + "% of the aggregate is coarser than " +
                                 "coarse_max = " + mm(dmax) + " and would have no place in the model; raise coarse_max");
    const double smallest_side = std::min({lx, ly, lz});
    if (!(4 * L <= smallest_side) || !(4 * dmax <= smallest_side))
      throw creepdem::StageError("the box (" + mm(lx) + " x " + mm(ly) + " x " + mm(lz) +
                                 ") must be at least 4 mortar spheres and 4 coarse aggregates wide");

    // Masses and volumes of the mix in the box.
    const double v_box = lx * ly * lz;
    const double A = (1.0 - air) * v_box / (1.0 / rho_a + ratio / rho_b);
    const double binder = ratio * A;
    const double fine = A * table.passing(dmin);
    const double coarse_target = A * (table.passing(dmax) - table.passing(dmin));
    const double mortar_mass = fine + binder;
    const double mortar_volume = fine / rho_a + binder / rho_b;
    const double rho_m = mortar_mass / mortar_volume;

    const CoarseDraw draw = draw_coarse_diameters(table, dmin, dmax, A, rho_a, [&] { return ctx.uniform(); });

    ctx.set_array("box", {lx, ly, lz});
    ctx.set_array("coarse_diameters", draw.diameters);
    ctx.set_array("mortar_diameter", {L});
    ctx.set_array("densities", {rho_a, rho_m});
    std::vector<double> aimed;
    for (const auto& s : table.sieves) aimed.push_back(s.size_m), aimed.push_back(s.passing);
    ctx.set_array("aggregate_mass_fractions", aimed);
    ctx.set_array("coarse_range", {dmin, dmax});
    ctx.set_array("mortar_fine_fraction", {fine / mortar_mass});
    ctx.set_array("air_voids_target", {air});

    ctx.set_result("aggregate_mass_kg", A);
    ctx.set_result("binder_mass_kg", binder);
    ctx.set_result("fine_aggregate_mass_kg", fine);
    ctx.set_result("coarse_mass_target_kg", coarse_target);
    ctx.set_result("coarse_mass_kg", draw.mass());
    ctx.set_result("coarse_count", double(draw.diameters.size()));
    ctx.set_result("coarse_volume_fraction_target", draw.mass() / rho_a / v_box);
    ctx.set_result("mortar_density_kg_m3", rho_m);
    ctx.set_result("mortar_volume_fraction_target", mortar_volume / v_box);
    ctx.set_result("air_voids_target", air);
    ctx.set_result("mortar_diameter_m", L);
    ctx.log("gradation: " + std::to_string(draw.diameters.size()) + " coarse aggregates, " +
            detail::g(draw.mass() * 1e3) + " g of " + detail::g(coarse_target * 1e3) + " g; mortar density " +
            detail::g(rho_m) + " kg/m^3");
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(Gradation)
