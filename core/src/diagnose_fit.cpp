// Levenberg-Marquardt for the small fits of the diagnosis (<= ~20 parameters, a few thousand samples).
#include <creepdem/diagnose_fit.hpp>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace creepdem::diagnose {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kLogClamp = 60;  // |log(value)| bound: keeps exp() finite whatever a trial step proposes
constexpr int kMaxIterations = 150;
constexpr int kScoutIterations = 12;  // per start, before the most promising starts are continued
// A chi-square decrease (in noise variances) that counts as no progress: the BIC differences that matter are
// of order 1 and more, so fitting on to 1e-3 only costs iterations in flat valleys.
constexpr double kTolerance = 1e-3;

class Problem {
 public:
  Problem(const MacroModel& m, const FitData& d, const std::vector<char>& use)
      : m_(m), d_(d), ns_(m.shared_params().size()), ng_(m.group_params().size()) {
    for (const auto& p : m.shared_params()) tr_.push_back(p.transform), lower_.push_back(p.lower);
    for (size_t g = 0; g < d.groups(); ++g)
      for (const auto& p : m.group_params()) tr_.push_back(p.transform), lower_.push_back(p.lower);
    for (size_t k = 0; k < d.curves.size(); ++k)
      if (use[k]) curves_.push_back(k), offset_.push_back(n_), n_ += d.curves[k].size();
  }
  size_t n() const { return n_; }
  size_t k() const { return tr_.size(); }
  bool positive(size_t j) const { return tr_[j] == Transform::positive; }

  double natural(size_t j, double u) const { return positive(j) ? lower_[j] + std::exp(u) : u; }
  double transformed(size_t j, double v) const {
    return positive(j) ? std::clamp(std::log(std::max(v - lower_[j], 1e-300)), -kLogClamp, kLogClamp) : v;
  }
  // d natural / d transformed
  double slope(size_t j, double u) const { return positive(j) ? std::exp(u) : 1.0; }
  void clamp(VectorXd& u) const {
    for (size_t j = 0; j < k(); ++j)
      if (tr_[j] == Transform::positive) u[Eigen::Index(j)] = std::clamp(u[Eigen::Index(j)], -kLogClamp, kLogClamp);
  }
  std::vector<double> to_natural(const VectorXd& u) const {
    std::vector<double> v(k());
    for (size_t j = 0; j < k(); ++j) v[j] = natural(j, u[Eigen::Index(j)]);
    return v;
  }
  // The group a parameter belongs to (-1: shared).
  int group_of(size_t j) const { return j < ns_ ? -1 : int((j - ns_) / ng_); }

  // Weighted residuals sqrt(w) (model - measured) of the curves in `only_group` (-1: all) into r.
  // Returns false if the model produced a non-finite strain.
  bool residuals(const std::vector<double>& p, VectorXd& r, int only_group = -1) const {
    for (size_t q = 0; q < curves_.size(); ++q) {
      const FitCurve& c = d_.curves[curves_[q]];
      if (only_group >= 0 && c.group != only_group) continue;
      buf_.resize(c.size());
      m_.predict(c, d_, p.data(), p.data() + ns_ + ng_ * size_t(c.group), buf_.data());
      for (size_t i = 0; i < c.size(); ++i) {
        const double v = std::sqrt(c.weight[i]) * (buf_[i] - c.measured[i]);
        if (!std::isfinite(v)) return false;
        r[Eigen::Index(offset_[q] + i)] = v;
      }
    }
    return true;
  }
  double cost(const VectorXd& u, VectorXd& r) const {
    r.resize(Eigen::Index(n_));
    return residuals(to_natural(u), r) ? r.squaredNorm() : std::numeric_limits<double>::infinity();
  }
  // Forward differences; a group's parameter only moves that group's curves.
  MatrixXd jacobian(const VectorXd& u, const VectorXd& r0) const {
    MatrixXd J = MatrixXd::Zero(Eigen::Index(n_), Eigen::Index(k()));
    VectorXd r = r0;
    for (size_t j = 0; j < k(); ++j) {
      VectorXd up = u;
      const double h = 1e-6 * std::max(1.0, std::abs(u[Eigen::Index(j)]));
      up[Eigen::Index(j)] += h;
      const int g = group_of(j);
      if (!residuals(to_natural(up), r, g)) {  // step out of the model's domain: try the other side
        up[Eigen::Index(j)] -= 2 * h;
        if (!residuals(to_natural(up), r, g)) continue;
        J.col(Eigen::Index(j)) = (r0 - r) / h;
      } else {
        J.col(Eigen::Index(j)) = (r - r0) / h;
      }
      for (size_t q = 0; q < curves_.size(); ++q)  // rows of other groups did not move
        if (g >= 0 && d_.curves[curves_[q]].group != g)
          J.col(Eigen::Index(j)).segment(Eigen::Index(offset_[q]), Eigen::Index(d_.curves[curves_[q]].size())).setZero();
      r = r0;
    }
    return J;
  }

 private:
  const MacroModel& m_;
  const FitData& d_;
  size_t ns_, ng_, n_ = 0;
  std::vector<Transform> tr_;
  std::vector<double> lower_;
  std::vector<size_t> curves_, offset_;
  mutable std::vector<double> buf_;
};

struct Run {
  VectorXd u;
  double cost = std::numeric_limits<double>::infinity();
  double lambda = 1e-3;
  int iterations = 0;
  bool converged = false;
};

// Continues `run` (from run.u) for at most `max_iterations` more iterations.
void levenberg_marquardt(const Problem& P, Run& run, int max_iterations) {
  VectorXd u = run.u, r, r_new;
  double cost = P.cost(u, r);
  run.cost = cost;
  if (!std::isfinite(cost) || run.converged) return;
  double lambda = run.lambda;
  int small_steps = 0;
  for (int it = 0; it < max_iterations; ++it) {
    ++run.iterations;
    const MatrixXd J = P.jacobian(u, r);
    const MatrixXd A = J.transpose() * J;
    const VectorXd g = J.transpose() * r;
    const double floor = 1e-12 * std::max(A.diagonal().maxCoeff(), 1e-300);
    bool accepted = false;
    double gain = 0;
    while (lambda < 1e16) {
      MatrixXd M = A;
      for (Eigen::Index j = 0; j < M.rows(); ++j) M(j, j) += lambda * std::max(A(j, j), floor) + floor;
      VectorXd u_new = u + M.ldlt().solve(-g);
      P.clamp(u_new);
      const double c = P.cost(u_new, r_new);
      if (c < cost) {
        gain = cost - c;
        u = u_new, r = r_new, cost = c;
        lambda = std::max(lambda / 3, 1e-12);
        accepted = true;
        break;
      }
      lambda *= 4;
    }
    if (!accepted) {
      run.converged = true;
      break;
    }
    small_steps = gain < std::max(kTolerance, 1e-10 * cost) ? small_steps + 1 : 0;
    if (small_steps >= 2) {
      run.converged = true;
      break;
    }
  }
  run.u = u, run.cost = cost, run.lambda = lambda;
}

// Standard errors from the SVD of the weighted Jacobian; a parameter with weight on a direction the data
// do not determine (singular value < 1e-8 of the largest) gets NaN.
std::vector<double> standard_errors(const Problem& P, const VectorXd& u, double s2) {
  VectorXd r;
  P.cost(u, r);
  const MatrixXd J = P.jacobian(u, r);
  Eigen::JacobiSVD<MatrixXd> svd(J, Eigen::ComputeThinV);
  const VectorXd sv = svd.singularValues();
  const MatrixXd& V = svd.matrixV();
  std::vector<double> se(P.k(), std::numeric_limits<double>::quiet_NaN());
  const double smax = sv.size() ? sv[0] : 0;
  for (size_t j = 0; j < P.k(); ++j) {
    double var = 0, null_weight = 0;
    for (Eigen::Index i = 0; i < sv.size(); ++i) {
      const double vji = V(Eigen::Index(j), i);
      if (sv[i] > 1e-8 * smax && sv[i] > 0) var += vji * vji / (sv[i] * sv[i]);
      else null_weight += vji * vji;
    }
    if (null_weight > 1e-6 || smax <= 0) continue;
    const double su = std::sqrt(s2 * var);
    se[j] = P.slope(j, u[Eigen::Index(j)]) * su;  // delta method to the natural value
  }
  return se;
}

// The curves of group g as a one-group data set.
FitData one_group(const FitData& d, int g, const std::vector<char>& use_curve, std::vector<char>& use_out) {
  FitData s;
  s.group_temperature_c = {d.group_temperature_c[size_t(g)]};
  s.sigma_ref = d.sigma_ref, s.t_ref = d.t_ref, s.noise = d.noise;
  use_out.clear();
  for (size_t k = 0; k < d.curves.size(); ++k)
    if (d.curves[k].group == g) {
      s.curves.push_back(d.curves[k]);
      s.curves.back().group = 0;
      use_out.push_back(use_curve[k]);
    }
  return s;
}

FitResult fit_joint(const MacroModel& m, const FitData& d, const std::vector<char>& use_curve,
                    const std::vector<std::vector<double>>& starts);

}  // namespace

double Misfit::rmse() const { return points ? std::sqrt(sse / double(points)) : 0.0; }

Misfit misfit(const MacroModel& m, const FitData& d, const std::vector<double>& p, const std::vector<char>& use_curve) {
  Misfit f;
  const size_t ns = m.shared_params().size(), ng = m.group_params().size();
  std::vector<double> pred;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    if (!use_curve[k]) continue;
    const FitCurve& c = d.curves[k];
    pred.resize(c.size());
    m.predict(c, d, p.data(), p.data() + ns + ng * size_t(c.group), pred.data());
    for (size_t i = 0; i < c.size(); ++i) {
      const double e = pred[i] - c.measured[i];
      f.chi2 += c.weight[i] * e * e, f.sse += e * e;
    }
    f.points += c.size();
  }
  return f;
}

// Without shared parameters the groups are independent problems: fitted one by one they converge each at
// its own pace (a joint fit runs until the slowest group has converged, re-evaluating all of them).
FitResult fit_model(const MacroModel& m, const FitData& d, const std::vector<char>& use_curve,
                    const std::vector<std::vector<double>>& starts) {
  const size_t ng = m.group_params().size();
  if (!m.shared_params().empty() || d.groups() < 2 || ng == 0) return fit_joint(m, d, use_curve, starts);
  FitResult out;
  out.converged = true;
  out.value.assign(ng * d.groups(), 0.0), out.std_error.assign(ng * d.groups(), 0.0);
  for (size_t g = 0; g < d.groups(); ++g) {
    std::vector<char> use;
    const FitData sub = one_group(d, int(g), use_curve, use);
    std::vector<std::vector<double>> sub_starts;
    for (const auto& s : starts) sub_starts.emplace_back(s.begin() + long(ng * g), s.begin() + long(ng * (g + 1)));
    const FitResult f = fit_joint(m, sub, use, sub_starts);
    std::copy(f.value.begin(), f.value.end(), out.value.begin() + long(ng * g));
    std::copy(f.std_error.begin(), f.std_error.end(), out.std_error.begin() + long(ng * g));
    out.chi2 += f.chi2, out.points += f.points, out.iterations += f.iterations;
    out.converged = out.converged && f.converged;
  }
  return out;
}

namespace {

FitResult fit_joint(const MacroModel& m, const FitData& d, const std::vector<char>& use_curve,
                    const std::vector<std::vector<double>>& starts) {
  const Problem P(m, d, use_curve);
  FitResult out;
  out.points = P.n();
  if (P.k() == 0) {
    out.chi2 = misfit(m, d, {}, use_curve).chi2;
    out.converged = true;
    return out;
  }
  // Every start a few iterations, then the two most promising to convergence.
  std::vector<Run> runs;
  for (const auto& s : starts) {
    Run r;
    r.u.resize(Eigen::Index(P.k()));
    for (size_t j = 0; j < P.k(); ++j) r.u[Eigen::Index(j)] = P.transformed(j, s.at(j));
    levenberg_marquardt(P, r, kScoutIterations);
    runs.push_back(std::move(r));
  }
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.cost < b.cost; });
  Run best;
  for (size_t q = 0; q < std::min<size_t>(2, runs.size()); ++q) {
    levenberg_marquardt(P, runs[q], kMaxIterations);
    if (runs[q].cost < best.cost) best = runs[q];
  }
  for (const auto& r : runs) out.iterations += r.iterations;
  if (!std::isfinite(best.cost)) {  // no start gave a finite misfit: report the first start, unfitted
    out.value = starts.front();
    out.std_error.assign(P.k(), std::numeric_limits<double>::quiet_NaN());
    out.chi2 = std::numeric_limits<double>::infinity();
    return out;
  }
  out.value = P.to_natural(best.u);
  out.chi2 = best.cost;
  out.converged = best.converged;
  const double dof = double(P.n()) - double(P.k());
  out.std_error = standard_errors(P, best.u, dof > 0 ? best.cost / dof : std::numeric_limits<double>::quiet_NaN());
  return out;
}

}  // namespace

StartInfo start_info(const FitData& d, const std::vector<char>& use_curve, FitResult* burgers) {
  const auto model = make_burgers_model();
  StartInfo guess_m, guess_s;
  for (size_t g = 0; g < d.groups(); ++g) {
    guess_m.group.push_back(burgers_guess(d, int(g), use_curve, false));
    guess_s.group.push_back(burgers_guess(d, int(g), use_curve, true));
  }
  auto starts = model->starts(d, guess_m);
  for (auto& s : model->starts(d, guess_s)) starts.push_back(s);
  FitResult fit = fit_model(*model, d, use_curve, starts);
  StartInfo info;
  for (size_t g = 0; g < d.groups(); ++g) {
    const double* p = fit.value.data() + 4 * g;
    info.group.push_back({p[0], p[1], p[2], p[3]});
  }
  std::vector<double> ends;
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const FitCurve& c = d.curves[k];
    if (use_curve[k] && c.load_end > c.load_begin) ends.push_back(c.measured[c.load_end - 1] * d.sigma_ref / c.load_mpa);
  }
  if (!ends.empty()) {
    std::nth_element(ends.begin(), ends.begin() + long(ends.size() / 2), ends.end());
    info.strain_ref = std::max(std::abs(ends[ends.size() / 2]), 1e-12);
  }
  if (burgers) *burgers = std::move(fit);
  return info;
}

}  // namespace creepdem::diagnose
