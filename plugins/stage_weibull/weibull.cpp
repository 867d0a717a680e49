// Stage `weibull`: heterogeneity of the aggregate or the mortar (Eq. 3, section 4.2 of Ye et al. 2020).
//
// Each selected contact gets a factor u drawn from a Weibull distribution of homogeneity m scaled to mean 1
// (weibull_math.hpp), and its own parameter set: the nominal set of its contact model with the values that
// depend on the heterogeneous modulus multiplied accordingly (add_param_set, then pair_param_set).
//   target = aggregate: u scales the aggregate's modulus E. Aggregate-aggregate contacts: k_n, k_s x u
//     (k_mn, k_ms, k_kn, k_ks for a Burger's-like law). Aggregate-mortar: Eq. 2's series springs
//     k_mn (or k_n) and k_ms (or k_s) are re-derived with E' = u E, G' = u G (the mortar's terms stay).
//   target = mortar: u scales all four Burger's parameters of the mortar (E1, E2, eta1, eta2 together, so
//     the time constants stay those of Table 2). Mortar-mortar: every k_* and c_* x u (Eq. 1 is linear).
//     Aggregate-mortar contacts are included by default (include_aggregate_mortar = 1): their mortar is the
//     same binder; there Eq. 2's k_mn, k_ms are re-derived with E1' = u E1 and the other terms x u.
//   `parameters` (comma-separated names) replaces these rules: exactly those parameters x u.
// The Eq. 2 re-derivation reads the blackboard "contact_macro" written by contact_assignment; it is applied
// as a ratio to the nominal value so user overrides of k_mn/k_ms keep their proportion.
// mode = contact (default): one draw per contact. mode = particle: one draw per aggregate body (a clump, or
// a free aggregate sphere) or per mortar sphere; a contact between two drawn bodies takes the series
// (harmonic) mean 2ab/(a+b) of their factors (two half-springs in series), otherwise the one side's factor.
// m = inf (the default) means uniform: nothing changes. m <= 0 is refused.
//
// Only contacts active now are changed: run it after contact_assignment and before loading; a contact that
// forms later, or any contact after reassign_contact_models(), gets its model's nominal set 0.
// Results: the sample mean and CV of the drawn factors next to the theory; the largest stiffness ratio applied.
// Blackboard: "heterogeneity" = [m, sample mean, sample CV, largest stiffness ratio] (the loading stage uses
// the last to keep its time step stable: the engine's critical step looks at each model's set 0 only).
#include <creepdem/stage_helper.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "../stage_contact_assignment/burgers_micro.hpp"
#include "../stage_contact_assignment/key_values.hpp"
#include "weibull_math.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;

enum Rule { kTimesU, kEq2Normal, kEq2Shear };
struct Change {
  int index;  // parameter index in the model
  Rule rule;
  bool stiffness;  // a k_* value (for the largest stiffness ratio)
};

// What the selected contact's model has of the names we know.
std::vector<Change> rules_for(const StageContext& ctx, int model, bool target_aggregate, bool aggregate_mortar,
                              const std::vector<std::string>& explicit_names) {
  auto idx = [&](const char* n) { return ctx.api->model_param_index(ctx.h, model, n); };
  std::vector<Change> out;
  auto add = [&](const std::string& n, Rule r) {
    const int i = idx(n.c_str());
    if (i >= 0) out.push_back({i, r, n.rfind("k_", 0) == 0});
    return i >= 0;
  };
  if (!explicit_names.empty()) {
    for (const auto& n : explicit_names)
      if (!add(n, kTimesU))
        throw StageError("weibull: contact model " + std::to_string(model) + " has no parameter '" + n + "'");
    return out;
  }
  const bool burgers_like = idx("k_mn") >= 0, linear_like = idx("k_n") >= 0;
  if (aggregate_mortar) {  // Eq. 2 springs re-derived; the mortar's own terms scale with a mortar target
    if (burgers_like) {
      add("k_mn", kEq2Normal), add("k_ms", kEq2Shear);
      if (!target_aggregate)
        for (const char* n : {"c_mn", "k_kn", "c_kn", "c_ms", "k_ks", "c_ks"}) add(n, kTimesU);
    } else if (linear_like) {
      add("k_n", kEq2Normal), add("k_s", kEq2Shear);
    }
  } else if (burgers_like) {
    for (const char* n : {"k_mn", "k_ms", "k_kn", "k_ks"}) add(n, kTimesU);
    if (!target_aggregate)
      for (const char* n : {"c_mn", "c_kn", "c_ms", "c_ks"}) add(n, kTimesU);
  } else if (linear_like) {
    add("k_n", kTimesU), add("k_s", kTimesU);
  }
  if (out.empty())
    throw StageError("weibull: contact model " + std::to_string(model) +
                     " has neither Burger's (k_mn, ...) nor linear (k_n, k_s) parameters; name the ones to scale "
                     "in the 'parameters' stage parameter");
  return out;
}

// Ratio of an Eq. 2 spring after scaling the aggregate (E, G) or the mortar (E1) by u.
struct Eq2 {
  double E = 0, G = 0, E1 = 0, nu = 0;
  bool known = false;
  double ratio(Rule r, double u, bool target_aggregate) const {
    const double a = r == kEq2Normal ? E : G * (1.0 + nu);  // the aggregate's term in the series formula
    // k ~ a E1 / (a + E1) (times constants that cancel in the ratio)
    return target_aggregate ? u * (a + E1) / (u * a + E1) : u * (a + E1) / (a + u * E1);
  }
};

double harmonic(double a, double b) { return 2 * a * b / (a + b); }

struct Weibull {
  static constexpr const char* name = "weibull";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "Weibull-distributed (Eq. 3) aggregate stiffness or mortar viscoelastic parameters";
  static constexpr const char* reads = "contacts";
  static constexpr const char* writes = "heterogeneity";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("m", "1", creepdem::kUnbounded, 0.0, creepdem::kUnbounded,
                             "homogeneity (Weibull shape); inf = uniform (no change)"),
      creepdem::text_param("target", "aggregate", "aggregate (its stiffness) or mortar (its Burger's parameters)"),
      creepdem::text_param("mode", "contact", "contact: one draw per contact; particle: one per body"),
      creepdem::number_param("include_aggregate_mortar", "1", 1.0, 0.0, 1.0,
                             "target mortar: also aggregate-mortar contacts (their mortar side)"),
      creepdem::text_param("parameters", "", "optional: exactly these contact parameters x factor (comma-separated)"),
  };

  static void run(StageContext& ctx) {
    const double m = ctx.number("m");
    const std::string target = ctx.text("target"), mode = ctx.text("mode");
    if (target != "aggregate" && target != "mortar")
      throw StageError("weibull: target must be 'aggregate' or 'mortar', got '" + target + "'");
    if (mode != "contact" && mode != "particle")
      throw StageError("weibull: mode must be 'contact' or 'particle', got '" + mode + "'");
    if (!(m > 0)) throw StageError("weibull: homogeneity m must be > 0 (m = inf: uniform), got " + std::to_string(m));
    const bool tagg = target == "aggregate";
    ctx.set_result("weibull_m", m);
    ctx.set_result_text("weibull_target", target);
    if (std::isinf(m)) {
      ctx.set_result("weibull_contacts_modified", 0.0);
      ctx.set_array("heterogeneity", {m, 1.0, 0.0, 1.0});
      ctx.log("weibull: m = inf, parameters stay uniform");
      return;
    }
    const std::vector<std::string> names = creepdem::kv::parse_names(ctx.text("parameters"));

    Eq2 eq2;
    if (ctx.has_array("contact_macro")) {
      const auto c = ctx.array("contact_macro");  // E1, E2, eta1, eta2, nu_m, E_a, nu_a, L, nu_eq2
      if (c.size() >= 9) eq2 = {c[5], creepdem::micro::shear_modulus(c[5], c[6]), c[0], c[8], true};
    }

    const size_t np = ctx.api->pair_count(ctx.h);
    const int32_t* pi = ctx.api->pair_i(ctx.h);
    const int32_t* pj = ctx.api->pair_j(ctx.h);
    const uint8_t* flags = ctx.api->pair_flags(ctx.h);
    const uint16_t* pm = ctx.api->pair_model(ctx.h);
    const uint32_t* ps = ctx.api->pair_param_set(ctx.h);
    const uint8_t* phase = ctx.api->phases(ctx.h);
    const int32_t* clump = ctx.api->clump_ids(ctx.h);
    const size_t n_particles = ctx.api->particle_count(ctx.h);
    const int target_phase = tagg ? 0 : 1;
    const bool with_am = tagg || ctx.number("include_aggregate_mortar") != 0;

    // Per-particle mode: one factor per body, drawn in particle order (reproducible).
    std::vector<double> body_factor;
    std::vector<double> samples;
    if (mode == "particle") {
      body_factor.assign(n_particles, 0.0);
      std::map<long, double> by_clump;
      for (size_t p = 0; p < n_particles; ++p) {
        if (phase[p] != target_phase) continue;
        if (clump[p] >= 0) {
          auto it = by_clump.find(clump[p]);
          if (it == by_clump.end()) {
            it = by_clump.emplace(clump[p], creepdem::weibull::draw(ctx.uniform(), m)).first;
            samples.push_back(it->second);
          }
          body_factor[p] = it->second;
        } else {
          body_factor[p] = creepdem::weibull::draw(ctx.uniform(), m);
          samples.push_back(body_factor[p]);
        }
      }
    }

    struct Pending {
      size_t pair;
      uint32_t set;
    };
    std::vector<Pending> pending;
    std::map<std::pair<int, uint32_t>, std::vector<double>> nominal;
    std::map<int, std::vector<Change>> rules_am, rules_other;
    double max_k_ratio = 1.0;
    std::vector<double> values;
    for (size_t k = 0; k < np; ++k) {
      if (!(flags[k] & 1) || pj[k] < 0) continue;
      const int a = phase[pi[k]], b = phase[pj[k]];
      const bool am = a != b;
      const bool selected = tagg ? (a == 0 || b == 0) : (a == 1 && b == 1) || (am && with_am);
      if (!selected) continue;
      double u;
      if (mode == "contact") {
        u = creepdem::weibull::draw(ctx.uniform(), m);
        samples.push_back(u);
      } else {
        const double fa = phase[pi[k]] == target_phase ? body_factor[pi[k]] : 0.0;
        const double fb = phase[pj[k]] == target_phase ? body_factor[pj[k]] : 0.0;
        u = fa > 0 && fb > 0 ? harmonic(fa, fb) : std::max(fa, fb);
      }
      const int model = pm[k];
      auto& table = am ? rules_am : rules_other;
      auto rit = table.find(model);
      if (rit == table.end()) rit = table.emplace(model, rules_for(ctx, model, tagg, am, names)).first;
      const auto key = std::make_pair(model, ps[k]);
      auto nit = nominal.find(key);
      if (nit == nominal.end()) {
        std::vector<double> v(size_t(std::max(0, ctx.api->model_param_count(ctx.h, model))));
        ctx.check(ctx.api->get_model_params(ctx.h, model, ps[k], v.data()), "get_model_params");
        nit = nominal.emplace(key, std::move(v)).first;
      }
      values = nit->second;
      for (const Change& c : rit->second) {
        double r = u;
        if (c.rule != kTimesU) {
          if (!eq2.known)
            throw StageError(
                "weibull: aggregate-mortar contacts need the blackboard 'contact_macro' "
                "(written by contact_assignment) to re-derive Eq. 2");
          r = eq2.ratio(c.rule, u, tagg);
        }
        values[size_t(c.index)] *= r;
        if (c.stiffness) max_k_ratio = std::max(max_k_ratio, r);
      }
      const int64_t set = ctx.api->add_param_set(ctx.h, model, values.data());
      if (set < 0) throw StageError(std::string("weibull: add_param_set: ") + ctx.api->last_error(ctx.h));
      pending.push_back({k, uint32_t(set)});
    }
    uint32_t* sets = ctx.api->pair_param_set(ctx.h);  // fetched again: nothing above may keep the old pointer
    for (const auto& p : pending) sets[p.pair] = p.set;

    double mean = 0, var = 0;
    for (double s : samples) mean += s;
    mean /= std::max<size_t>(1, samples.size());
    for (double s : samples) var += (s - mean) * (s - mean);
    var /= samples.size() > 1 ? double(samples.size() - 1) : 1.0;
    const double cv = mean > 0 ? std::sqrt(var) / mean : 0.0;
    ctx.set_result_text("weibull_mode", mode);
    ctx.set_result("weibull_sample_count", double(samples.size()));
    ctx.set_result("weibull_factor_mean", mean);
    ctx.set_result("weibull_factor_cv", cv);
    ctx.set_result("weibull_theory_cv", creepdem::weibull::theory_cv(m));
    ctx.set_result("weibull_contacts_modified", double(pending.size()));
    ctx.set_result("weibull_max_stiffness_ratio", max_k_ratio);
    ctx.set_array("heterogeneity", {m, mean, cv, max_k_ratio});
    ctx.log("weibull: " + std::to_string(pending.size()) + " " + target +
            " contacts heterogeneous, m = " + std::to_string(m));
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(Weibull)
