// Stage `conversion_calibration`: the extension for the cause `micro_macro_scaling` (creepdem diagnose).
//
// Eq. 1 and Eq. 2 turn the mortar's macro Burger's moduli and viscosities into contact springs and dashpots
// by the particle size L alone; the packing (coordination, contact areas, the aggregate skeleton) is left
// out, so a specimen built with them can be uniformly too stiff or too soft. This stage multiplies every
// spring and dashpot of the Burger's-family contacts (mortar-mortar and aggregate-mortar, the ones Eq. 1 / 2
// made) by `factor`: a network of such contacts with rigid-enough aggregate then creeps with its compliance
// divided by the factor, with the shape of its curve kept (all time constants eta/E stay). The factor is
// calibrated on a virtual test: `pipelines/discrepancy.yaml` runs the specimen at the measured conditions,
// compares with the curves it calibrates on and sets the factor that makes them agree (core/src/discrepancy.cpp).
//
// Run it after contact_assignment (and after weibull, whose per-contact sets it scales too) and before
// loading. Contacts that form later take the scaled parameters as well (each phase pair's default set is
// replaced by its scaled copy). Linear aggregate-aggregate contacts and platen contacts are not touched.
// factor = 1 changes nothing.
#include <creepdem/stage_helper.hpp>

#include <cmath>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

namespace {

using creepdem::StageContext;
using creepdem::StageError;

// The spring and dashpot names of the Burger's family (contact_burgers and its extensions, Prony included).
constexpr const char* kScaled[] = {"k_mn",  "c_mn",  "k_kn",  "c_kn",  "k_ms",  "c_ms",  "k_ks",  "c_ks",
                                   "k_kn2", "c_kn2", "k_kn3", "c_kn3", "k_kn4", "c_kn4", "k_ks2", "c_ks2",
                                   "k_ks3", "c_ks3", "k_ks4", "c_ks4", "c_p",   "c_ps"};

struct ConversionCalibration {
  static constexpr const char* name = "conversion_calibration";
  static constexpr const char* version = "1.0.0";
  static constexpr const char* summary =
      "scales the Eq. 1 / Eq. 2 Burger's contact springs and dashpots by one calibrated factor (packing)";
  static constexpr const char* reads = "contacts";
  static constexpr const char* writes = "conversion";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("factor", "1", 1.0, 1e-6, 1e6,
                             "multiplies every Burger's spring and dashpot (compliance / factor); 1: no change"),
  };

  static void run(StageContext& ctx) {
    const double factor = ctx.number("factor");
    ctx.set_result("conversion_factor", factor);
    if (factor == 1.0) {
      ctx.set_result("conversion_contacts_scaled", 0.0);
      ctx.log("conversion_calibration: factor 1, nothing changed");
      return;
    }
    const auto& api = *ctx.api;
    const size_t np = api.pair_count(ctx.h);
    const int32_t* pi = api.pair_i(ctx.h);
    const int32_t* pj = api.pair_j(ctx.h);
    const uint8_t* flags = api.pair_flags(ctx.h);
    const uint16_t* pm = api.pair_model(ctx.h);
    const uint32_t* ps = api.pair_param_set(ctx.h);
    const uint8_t* phase = api.phases(ctx.h);

    // The parameter indices a model has of kScaled (empty: not of the Burger's family).
    std::map<int, std::vector<int>> indices;
    auto scaled_indices = [&](int model) -> const std::vector<int>& {
      auto it = indices.find(model);
      if (it != indices.end()) return it->second;
      std::vector<int> idx;
      if (api.model_param_index(ctx.h, model, "k_mn") >= 0)
        for (const char* n : kScaled)
          if (const int i = api.model_param_index(ctx.h, model, n); i >= 0) idx.push_back(i);
      return indices.emplace(model, idx).first->second;
    };
    // One scaled copy per (model, set) in use.
    std::map<std::pair<int, uint32_t>, uint32_t> copies;
    auto scaled_set = [&](int model, uint32_t set) {
      const auto key = std::make_pair(model, set);
      if (auto it = copies.find(key); it != copies.end()) return it->second;
      std::vector<double> v(size_t(std::max(0, api.model_param_count(ctx.h, model))));
      ctx.check(api.get_model_params(ctx.h, model, set, v.data()), "get_model_params");
      for (int i : scaled_indices(model)) v[size_t(i)] *= factor;  // inf (locked) stays inf
      const int64_t s = api.add_param_set(ctx.h, model, v.data());
      if (s < 0) throw StageError(std::string("conversion_calibration: add_param_set: ") + api.last_error(ctx.h));
      return copies.emplace(key, uint32_t(s)).first->second;
    };

    std::vector<std::pair<size_t, uint32_t>> pending;
    std::set<std::tuple<int, int, int>> phase_pairs;  // (phase a, phase b, model) of the scaled contacts
    for (size_t k = 0; k < np; ++k) {
      if (!(flags[k] & 1) || pj[k] < 0) continue;  // inactive, or a wall contact (platen)
      const int model = pm[k];
      if (scaled_indices(model).empty()) continue;  // linear aggregate-aggregate
      pending.emplace_back(k, scaled_set(model, ps[k]));
      const int a = phase[pi[k]], b = phase[pj[k]];
      phase_pairs.emplace(std::min(a, b), std::max(a, b), model);
    }
    // Contacts that form during the test: the phase pair's default becomes the scaled nominal set.
    for (const auto& [a, b, model] : phase_pairs)
      ctx.check(api.assign_contacts(ctx.h, a, b, model, scaled_set(model, 0)), "assign_contacts");
    uint32_t* sets = api.pair_param_set(ctx.h);  // fetched again after add_param_set
    for (const auto& [k, s] : pending) sets[k] = s;
    ctx.set_result("conversion_contacts_scaled", double(pending.size()));
    ctx.log("conversion_calibration: " + std::to_string(pending.size()) +
            " Burger's contacts, springs and dashpots x " + std::to_string(factor));
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(ConversionCalibration)
