// The measurement noise, estimated without any model: within a stretch at constant stress a creep curve is
// smooth on the scale of a few samples, so the deviation of each sample from the straight line through its
// two neighbours is noise (plus a curvature term that is small once the first samples after a stress step
// are left out). Its variance, 1 + wa^2 + wb^2 times the sample variance, is fitted as abs^2 + rel^2 strain^2
// over bins of strain level, with the bin medians (robust to the few samples a fast transient still spoils).
#include <creepdem/diagnose_data.hpp>

#include <algorithm>
#include <cmath>

namespace creepdem::diagnose {
namespace {

constexpr double kMedianChi2One = 0.45493642311957;  // median of a chi-square with one degree of freedom
constexpr size_t kSettle = 3;                        // samples after a stress step left out (fast transients)

struct Sample {
  double level2, var;  // strain^2, noise variance estimate from one second difference
};

std::vector<Sample> second_differences(const std::vector<FitCurve>& curves) {
  std::vector<Sample> out;
  for (const auto& c : curves) {
    const double tol = 0.02 * c.load_mpa;
    size_t steady = 0;  // samples since the last stress step
    for (size_t i = 0; i + 1 < c.size(); ++i) {
      if (i > 0 && std::abs(c.stress[i] - c.stress[i - 1]) > tol) steady = 0;
      const bool next_same = std::abs(c.stress[i + 1] - c.stress[i]) <= tol;
      if (i >= 1 && steady >= kSettle && next_same) {
        const double h1 = c.t[i] - c.t[i - 1], h2 = c.t[i + 1] - c.t[i];
        const double wa = h2 / (h1 + h2), wb = h1 / (h1 + h2);
        const double e = c.measured[i] - (wa * c.measured[i - 1] + wb * c.measured[i + 1]);
        out.push_back({c.measured[i] * c.measured[i], e * e / (1 + wa * wa + wb * wb)});
      }
      ++steady;
    }
  }
  return out;
}

}  // namespace

NoiseModel estimate_noise(const std::vector<FitCurve>& curves) {
  NoiseModel m;
  auto s = second_differences(curves);
  m.samples = s.size();
  double typical = 0;  // median |strain|, for the floors below
  {
    std::vector<double> lv;
    for (const auto& c : curves)
      for (double e : c.measured) lv.push_back(std::abs(e));
    std::nth_element(lv.begin(), lv.begin() + long(lv.size() / 2), lv.end());
    typical = lv.empty() ? 1e-3 : std::max(lv[lv.size() / 2], 1e-12);
  }
  if (s.size() < 20) {  // too few samples to tell: a 1% relative noise, stated as such in the evidence
    m.rel = 0.01, m.abs = 0.01 * typical * 0.1;
    return m;
  }
  std::sort(s.begin(), s.end(), [](const Sample& a, const Sample& b) { return a.level2 < b.level2; });
  const size_t bins = std::clamp<size_t>(s.size() / 40, 1, 8);
  std::vector<double> x2, var;
  for (size_t b = 0; b < bins; ++b) {
    const size_t lo = s.size() * b / bins, hi = s.size() * (b + 1) / bins;
    std::vector<double> v;
    double sx = 0;
    for (size_t k = lo; k < hi; ++k) v.push_back(s[k].var), sx += s[k].level2;
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    x2.push_back(sx / double(hi - lo));
    var.push_back(std::max(v[v.size() / 2] / kMedianChi2One, 1e-40));
  }
  // Relative least squares of var = A + B x2 (each bin's variance is uncertain in proportion to itself),
  // with A, B >= 0: try both free, then each alone, keep the best admissible one.
  auto misfit = [&](double A, double B) {
    double r = 0;
    for (size_t b = 0; b < bins; ++b) r += std::pow((A + B * x2[b]) / var[b] - 1, 2);
    return r;
  };
  double saa = 0, sab = 0, sbb = 0, sa = 0, sb = 0;
  for (size_t b = 0; b < bins; ++b) {
    const double a = 1 / var[b], c = x2[b] / var[b];
    saa += a * a, sab += a * c, sbb += c * c, sa += a, sb += c;
  }
  double bestA = sa / saa, bestB = 0, best = misfit(bestA, 0);
  if (const double B = sb / sbb, r = misfit(0, B); r < best) bestA = 0, bestB = B, best = r;
  if (const double det = saa * sbb - sab * sab; bins >= 2 && det > 0) {
    const double A = (sa * sbb - sb * sab) / det, B = (saa * sb - sab * sa) / det;
    if (A >= 0 && B >= 0 && misfit(A, B) < best) bestA = A, bestB = B;
  }
  m.abs = std::sqrt(std::max(bestA, 0.0));
  m.rel = std::sqrt(std::max(bestB, 0.0));
  // Floors: a zero absolute term would give the near-zero strains of a recovery infinite weight.
  const double sd_typical = m.sd(typical);
  m.abs = std::max(m.abs, 0.05 * sd_typical);
  return m;
}

}  // namespace creepdem::diagnose
