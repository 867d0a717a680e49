// Weighted least squares of a macro model to measured curves: Levenberg-Marquardt in the transformed
// parameters (log of positive ones), forward-difference Jacobian, multi-start, and parameter uncertainties
// from the Jacobian at the optimum (covariance = s^2 (J^T J)^-1 with s^2 the reduced chi-square).
#pragma once
#include <creepdem/diagnose_models.hpp>

#include <vector>

namespace creepdem::diagnose {

struct FitResult {
  std::vector<double> value;      // natural parameter values, laid out as MacroModel describes
  std::vector<double> std_error;  // one standard error each; NaN where the data do not determine it
  double chi2 = 0;                // sum of weight * (model - measured)^2 over the fitted samples
  size_t points = 0;              // fitted samples
  int iterations = 0;
  bool converged = false;
};

// Fits `m` to the measured strain of the curves k with use_curve[k] != 0, from every start; returns the best.
// A model without parameters is evaluated as it is.
FitResult fit_model(const MacroModel& m, const FitData& d, const std::vector<char>& use_curve,
                    const std::vector<std::vector<double>>& starts);

// Misfit of given parameters on the curves k with use_curve[k] != 0.
struct Misfit {
  double chi2 = 0;  // weighted
  double sse = 0;   // unweighted, strain^2
  size_t points = 0;
  double rmse() const;
};
Misfit misfit(const MacroModel& m, const FitData& d, const std::vector<double>& p, const std::vector<char>& use_curve);

// The starting point of every extended model: a Burger's fit per group to the measured curves in use, started
// from guesses read off the measured and off the simulated curves. `burgers` receives that fit if given.
StartInfo start_info(const FitData& d, const std::vector<char>& use_curve, FitResult* burgers = nullptr);

}  // namespace creepdem::diagnose
