// Contact plugin `example_hertz`, built outside the creepdem tree: Hertz's elastic normal force between
// two spheres of one material, with no shear. An example of the plugin SDK, not a model of the paper.
//
//   F_n = 4/3 E* sqrt(R*) overlap^(3/2),  E* = E / (2 (1 - nu^2)),  R* = r_i r_j / (r_i + r_j)
// (against a wall, a rigid half-space: E* = E / (1 - nu^2) and R* = r_i).
#include <creepdem/plugin_helper.hpp>

#include <cmath>
#include <string>

namespace {

enum P { kYoung, kPoisson, kReferenceRadius };

struct ExampleHertz {
  static constexpr const char* name = "example_hertz";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary = "Hertz elastic normal contact, no shear (out-of-tree SDK example)";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("youngs_modulus", "Pa", 0.0, 1.0, 1e13, "Young's modulus E of the spheres", true),
      creepdem::number_param("poisson_ratio", "1", 0.25, 0.0, 0.5, "Poisson's ratio nu (below 0.5)"),
      creepdem::number_param("reference_radius", "m", 1e-3, 1e-9, 1e3,
                             "radius at which stiffness() is evaluated (for the time step only)"),
  };

  // Checks a per-key range cannot express: ranges are inclusive, and a solid's nu must stay below 0.5.
  static std::string check(const double* p) {
    if (p[kPoisson] >= 0.5) return "poisson_ratio must be below 0.5";
    return {};
  }

  static double effective_modulus(const double* p, bool wall) {
    const double e = p[kYoung] / (1 - p[kPoisson] * p[kPoisson]);
    return wall ? e : 0.5 * e;
  }
  static double effective_radius(const creepdem_contact_input& in) {
    return in.radius_j > 0 ? in.radius_i * in.radius_j / (in.radius_i + in.radius_j) : in.radius_i;
  }

  // Hertz is stiffer the deeper the overlap: report dF/d(overlap) of two reference spheres at an overlap
  // of 1% of their radius, a typical working point for the critical time step.
  static void stiffness(const double* p, double& kn, double& ks) {
    const double r_eff = 0.5 * p[kReferenceRadius];
    kn = 2 * effective_modulus(p, false) * std::sqrt(r_eff * 0.01 * p[kReferenceRadius]);
    ks = 0;
  }

  static void compute(const double* p, const creepdem_contact_input& in, double*, creepdem_contact_output& out) {
    const double d = in.overlap;
    out.normal_force =
        d > 0 ? 4.0 / 3.0 * effective_modulus(p, in.radius_j == 0) * std::sqrt(effective_radius(in)) * d * std::sqrt(d)
              : 0.0;
    out.shear_force[0] = out.shear_force[1] = out.shear_force[2] = 0;
  }

  // Elastic energy: integral of F_n d(overlap) = 8/15 E* sqrt(R*) overlap^(5/2).
  static double stored_energy(const double* p, const creepdem_contact_input& in, const double*) {
    const double d = in.overlap;
    return d > 0 ? 8.0 / 15.0 * effective_modulus(p, in.radius_j == 0) * std::sqrt(effective_radius(in)) *
                       d * d * std::sqrt(d)
                 : 0.0;
  }
};

}  // namespace

CREEPDEM_CONTACT_PLUGIN(ExampleHertz)
