// Residual statistics that describe how the measured curves differ from the simulated ones, one family per
// cause. They are the evidence the report states in words and numbers; the decision itself is the model
// comparison (diagnose.cpp), and these say whether the curves show the signature of the chosen cause.
#pragma once
#include <creepdem/diagnose_data.hpp>
#include <creepdem/diagnose_fit.hpp>

#include <string>
#include <vector>

namespace creepdem::diagnose {

struct Statistics {
  // none: the simulation's misfit in units of the measurement noise (1: within noise).
  double base_rms_over_noise = 0;
  // micro_macro_scaling: best single factor measured/simulated, its standard error, the misfit left after it
  // (noise units) and the constancy of per-curve factors (reduced chi-square of their scatter; 1: constant).
  double scale_factor = 1, scale_factor_se = 0, scaled_rms_over_noise = 0, curve_factor_chi2 = 0;
  // retardation_spectrum: BIC(one Kelvin) - BIC(two Kelvin) of linear viscoelastic fits to all curves
  // (large and positive: creep and recovery need more than one retardation time).
  double spectrum_delta_bic = 0;
  // stress_nonlinearity: d ln J / d ln stress of the compliance at the end of loading within each
  // temperature group (0 for a linear material), measured and simulated, with the measured one's error.
  double stress_exponent = 0, stress_exponent_se = 0, stress_exponent_simulated = 0;
  bool several_stresses = false;
  // tertiary_damage: the creep rate of the last fifth of a loading phase against the smallest rate of the
  // second to fourth fifths: the largest z-score over the curves (> 0: accelerating) and that rate ratio.
  double late_acceleration_z = 0, late_rate_ratio = 1;
  std::string late_acceleration_curve;
  // viscoplastic_flow: strain left at the end of recovery beyond the Boltzmann prediction of a linear
  // viscoelastic model (two Kelvin elements) fitted to the loading phases only: absolute, relative to that
  // prediction, and in noise units of the mean over the last 20% of the recovery.
  bool has_recovery = false;
  double recovery_excess = 0, recovery_excess_rel = 0, recovery_excess_z = 0;
};

// burgers, spectrum: the Burger's and the two-Kelvin fits to all curves.
Statistics describe(const FitData& d, const FitResult& burgers, const FitResult& spectrum);

// The same curves cut to their loading phases (everything before the end of loading).
FitData loading_phases(const FitData& d);

}  // namespace creepdem::diagnose
