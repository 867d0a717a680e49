// The data the diagnosis works on: measured curves paired with the simulated ones (brought onto the measured
// sample times), grouped by temperature, with a noise model for the measured strain.
#pragma once
#include <creepdem/curves.hpp>

#include <string>
#include <vector>

namespace creepdem::diagnose {

// Standard deviation of one measured strain sample: sd^2 = abs^2 + (rel * strain)^2. Estimated from the
// high-frequency content of the measured curves (noise_model.cpp), so it does not depend on any model.
struct NoiseModel {
  double abs = 0, rel = 0;
  size_t samples = 0;  // second differences the estimate rests on
  double sd(double strain) const;
};

// One measured curve ready for fitting. The stress history is piecewise constant: stress[i] acts from t[i]
// until t[i+1] (the curve format's "stress at that time"; a step load at t = 0 gives strain stress/E1 at
// t = 0). Before the first sample the curve was at stress[0] since time 0 (or since t[0] if t[0] < 0).
struct FitCurve {
  std::string name;
  int group = 0;                 // temperature group (index into FitData::group_temperature_c)
  double temperature_c = 0;      // median of the curve's temperature column
  double load_mpa = 0;           // loading stress: the largest |stress| of the curve
  double load_duration_s = 0;    // time spent at or above half the loading stress
  double history_start_s = 0;    // min(0, t[0])
  size_t first_line = 0;         // line of the curve's first row in the measured file (0: not from a file)
  std::vector<double> t, stress, measured, weight;  // weight = 1 / sd^2
  std::vector<double> simulated;      // the simulation's trend at t (its raw values when not smoothed)
  std::vector<double> simulated_raw;  // the simulated values interpolated to t, scatter included
  size_t size() const { return t.size(); }
  // The loading phase: samples [load_begin, load_end) at >= 90% of the loading stress; recovery: samples
  // after it at <= 20% of it (empty when the test has no recovery).
  size_t load_begin = 0, load_end = 0, recovery_begin = 0;
  bool has_recovery() const { return recovery_begin < t.size(); }
};

struct FitData {
  std::vector<FitCurve> curves;
  // The simulated curves' own scatter (DEM fluctuations) and whether their smooth trend replaced them: a
  // prediction that carries its own noise would lose every comparison to a smooth refit for that reason
  // alone, so the simulation is compared through its trend (see smooth_trend).
  NoiseModel simulated_noise;
  bool simulated_smoothed = false;
  double smoothing_rms_over_noise = 0;  // RMS(raw - trend) / simulated noise (about 1 when the trend is right)
  std::vector<double> group_temperature_c;
  double sigma_ref = 1;  // reference stress of the nonlinear laws: the largest loading stress [MPa]
  double t_ref = 1;      // reference time: the longest loading duration [s]
  NoiseModel noise;
  size_t points() const;
  size_t groups() const { return group_temperature_c.size(); }
};

// Pairs measured and simulated curves by name (every curve must be in both files), checks that each pair has
// the same loading stress, interpolates the simulated strain onto the measured times (never across a stress
// step: on the side of the step whose stress matches), groups curves by temperature (0.5 C) and estimates
// the noise. Throws Error naming the file and line of the offending row. The labels name the files.
FitData prepare_data(const std::vector<Curve>& measured, const std::vector<Curve>& simulated,
                     const std::string& measured_label, const std::string& simulated_label);

// The trend of one curve: within each stretch of constant stress (>= 12 samples) a least-squares fit of
// a + b t' + sum_j c_j (1 - exp(-t'/tau_j)) (t' since the stretch began, tau_j log-spaced over the stretch);
// shorter stretches (ramps) are kept as they are.
std::vector<double> smooth_trend(const Curve& c, double load_mpa);

// The noise model of the measured curves (from second differences within constant-stress stretches).
NoiseModel estimate_noise(const std::vector<FitCurve>& curves);

}  // namespace creepdem::diagnose
