// The macro (mixture-level) creep models the diagnosis fits to measured curves: one extended model per cause,
// plus the plain Burger's body that starts them. Strains are dimensionless, stresses in MPa, moduli in MPa,
// viscosities in MPa*s, times in s. All models take any piecewise-constant stress history (FitCurve), so a
// recovery is predicted by the model itself, not by a formula for one load step.
#pragma once
#include <creepdem/diagnose_data.hpp>

#include <array>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace creepdem::diagnose {

// The causes, in the order the diagnosis reports them (names are fixed: diagnosis.json uses them).
inline constexpr std::array<const char*, 6> kCauses = {
    "none", "micro_macro_scaling", "retardation_spectrum", "stress_nonlinearity", "tertiary_damage",
    "viscoplastic_flow"};

// A positive parameter is fitted as log(value) (it stays positive, and relative steps suit its scale).
enum class Transform { positive, real };

struct ParamSpec {
  std::string name, unit, meaning;
  Transform transform = Transform::positive;
  double lower = 0;  // positive: value = lower + exp(fitted)
};

// Burger's parameters of one temperature group.
struct Burgers {
  double E1 = 1, eta1 = 1, E2 = 1, tau2 = 1;  // MPa, MPa*s, MPa, s (eta2 = E2 tau2)
};

// What the extended models start from: Burger's fits to the measured (training) curves, one per group.
struct StartInfo {
  std::vector<Burgers> group;
  double strain_ref = 1e-3;  // typical measured strain at the end of loading at the highest stress
};

// A parameter vector is laid out as [shared..., group 0..., group 1..., ...].
class MacroModel {
 public:
  virtual ~MacroModel() = default;
  virtual std::string cause() const = 0;
  virtual std::string name() const = 0;
  virtual std::string description() const = 0;
  virtual std::vector<ParamSpec> shared_params() const { return {}; }
  virtual std::vector<ParamSpec> group_params() const { return {}; }
  // Strain at every sample of curve c for the natural parameter values `shared` and `group` (its group's).
  virtual void predict(const FitCurve& c, const FitData& d, const double* shared, const double* group,
                       double* out) const = 0;
  // Starting points for the fit (full natural parameter vectors).
  virtual std::vector<std::vector<double>> starts(const FitData& d, const StartInfo& s) const = 0;

  size_t parameter_count(size_t groups) const { return shared_params().size() + groups * group_params().size(); }
};

// exp(-dt/tau), recomputed only when dt or tau change (samples are mostly evenly spaced).
struct DecayCache {
  double dt = -1, tau = -1, value = 1;
  double operator()(double step, double time_constant) {
    if (step != dt || time_constant != tau) dt = step, tau = time_constant, value = std::exp(-step / time_constant);
    return value;
  }
};

std::unique_ptr<MacroModel> make_burgers_model();  // the 4-parameter Burger's body (for starting points)
// One extended model per cause, in the order of kCauses.
std::vector<std::unique_ptr<MacroModel>> make_candidate_models();

// Burger's starting guesses for one group read off its curves (initial jump, late slope, primary creep);
// `use_simulated` reads the simulated strain instead of the measured one.
Burgers burgers_guess(const FitData& d, int group, const std::vector<char>& use_curve, bool use_simulated);

// Predicts every curve of d into out[k] (k = curve index) with the full natural parameter vector p.
void predict_all(const MacroModel& m, const FitData& d, const std::vector<double>& p,
                 std::vector<std::vector<double>>& out);

}  // namespace creepdem::diagnose
