// Stage `contact_assignment`: gives every phase pair its contact law and parameters, then bonds the contacts
// of the prepared specimen (the binder) so they carry tension from a stress-free reference.
//
// Macro parameters: the mortar's Burger's E1, E2 (Pa), eta1, eta2 (Pa*s) from Table 2 at the run's temperature
// (25, 40 or 60 deg C), each overridable by a stage parameter; at any other temperature all four must be given.
// Micro parameters (burgers_micro.hpp; L = the mortar sphere diameter, blackboard "mortar_diameter"):
//   mortar-mortar      burgers, Eq. 1 with nu_mortar (default 0.5: it reproduces Table 3's shear/normal ratio)
//   aggregate-mortar   burgers, Eq. 2 with E = 55 GPa, nu = 0.25 (G = E / (2 (1 + nu))) for the aggregate and
//                      nu_eq2 (default 0.25, the reading Table 3 supports) in Eq. 2's (1 + nu) factors
//   aggregate-agg.     linear, k_n = 2 E L, k_s = E L/(1 + nu) (the beam convention of Eq. 1), friction 0.5
//   particle-platen    platen (platen_contact.cpp: linear springs from the overlap the contact has when it is
//                      made, so the platens start seated without the specimen stages' pressing preload),
//                      k_n = wall_stiffness_factor x (mortar-mortar k_mn), k_s likewise x k_ms, friction
//                      wall_friction = 0.5 (unlubricated steel platens hold the specimen's ends sideways).
//                      wall_friction = 0 gives frictionless platens (k_s = 0), the idealised test; the engine's
//                      quasi-static solver cannot yet handle the lateral rigid-body modes that leaves.
//                      wall_model: linear keeps the preparation's wall overlaps as preload.
// The law of each pair is a TEXT parameter (e.g. mortar_mortar_model: burgers). The stage derives parameters
// for `burgers` and its extensions `burgers_*` (the two mortar pairs: the ten Burger's parameters, which every
// extension takes; its own, e.g. n_m of burgers_powerlaw, are given as below), `linear` (every pair) and
// `platen` (walls); for any other contact plugin, or to change a derived value, give them as
// "<pair>_params: key=value, ..." (SI), passed to the plugin as is.
//
// Bond slip: the bonds start stress-free (F_n = 0), so with PFC's rule (slip at friction |F_n|) every bond
// would begin with no shear strength at all and the specimen would be a frictionless heap held by normal
// springs: floppy clumps, which the quasi-static solver cannot equilibrate (clumps rotating by radians per
// step were measured on the quick creep_validation specimen). The default bond_slip = 0 lets the binder
// bonds carry shear through their Burger's shear elements, and friction acts on contacts made later.
//
// Bonding: bond_current_contacts() marks every particle-particle contact now active as bonded (all three phase
// pairs: the API has no per-pair bonding; aggregate-aggregate contacts are rare inside the mortar matrix),
// then reassign_contact_models() re-creates them so each law records its current overlap as the
// zero-force reference.
//
// Blackboard: writes "contact_macro" = [E1, E2, eta1, eta2, nu_mortar, E_aggregate, nu_aggregate, L, nu_eq2]
// for the weibull stage (it re-derives Eq. 2 with a scaled aggregate or mortar modulus).
// Results: contact_count_<pair>, bonded_contact_count, macro_E1_pa ... macro_eta2_pa_s, macro_source, and every
// value handed to a contact plugin as assigned_<pair>_<parameter>_<unit> (e.g. assigned_mortar_mortar_k_mn_n_per_m;
// "assigned_" so they do not collide with micro_parameters' audit keys); pair is mortar_mortar,
// aggregate_mortar, aggregate_aggregate or wall.
#include <creepdem/stage_helper.hpp>

#include <cmath>
#include <optional>
#include <string>

#include "burgers_micro.hpp"
#include "key_values.hpp"

namespace {

using creepdem::StageContext;
using creepdem::StageError;
namespace micro = creepdem::micro;
namespace kv = creepdem::kv;

enum Pair { kMortarMortar, kAggregateMortar, kAggregateAggregate, kWall, kPairCount };
constexpr const char* kPairName[kPairCount] = {"mortar_mortar", "aggregate_mortar", "aggregate_aggregate", "wall"};

struct Inputs {
  micro::BurgersMacro macro;
  double L, nu_m, nu_eq2, E_a, nu_a, mu_mortar, mu_aggregate, wall_factor, mu_wall;
  double bond_slip;  // the plugins' bonded_friction: 1 bonds slip at friction |F_n|, 0 they never slip
};

// Parameters this stage knows how to derive for `model` on `pair`; nullopt when it has no rule.
std::optional<kv::List> derive(const std::string& model, Pair pair, const Inputs& in) {
  std::string model_for_rules = model;  // `platen` takes the wall values of `linear`
  const micro::BurgersMicro mm = micro::mortar_mortar(in.macro, in.L, in.nu_m);
  const micro::BurgersMicro am = micro::aggregate_mortar(in.macro, in.L, in.nu_eq2, in.E_a, in.nu_a);
  const bool burgers_family = model == "burgers" || model.rfind("burgers_", 0) == 0;
  if (burgers_family && (pair == kMortarMortar || pair == kAggregateMortar)) {
    const micro::BurgersMicro& b = pair == kMortarMortar ? mm : am;
    return kv::List{{"k_mn", b.k_mn},     {"c_mn", b.c_mn},     {"k_kn", b.k_kn},
                    {"c_kn", b.c_kn},     {"k_ms", b.k_ms},     {"c_ms", b.c_ms},
                    {"k_ks", b.k_ks},     {"c_ks", b.c_ks},     {"friction", in.mu_mortar},
                    {"bonded_friction", in.bond_slip}};
  }
  if (model == "platen" && pair == kWall) model_for_rules = "linear";
  if (model_for_rules == "linear") {
    switch (pair) {
      case kMortarMortar:  // the mortar's instantaneous (Maxwell) springs
        return kv::List{{"k_n", mm.k_mn}, {"k_s", mm.k_ms}, {"friction", in.mu_mortar},
                        {"bonded_friction", in.bond_slip}};
      case kAggregateMortar:
        return kv::List{{"k_n", am.k_mn}, {"k_s", am.k_ms}, {"friction", in.mu_mortar},
                        {"bonded_friction", in.bond_slip}};
      case kAggregateAggregate: {
        const micro::LinearMicro e = micro::elastic(in.E_a, in.nu_a, in.L);
        return kv::List{{"k_n", e.k_n}, {"k_s", e.k_s}, {"friction", in.mu_aggregate},
                        {"bonded_friction", in.bond_slip}};
      }
      case kWall: {
        const double ks = in.mu_wall > 0 ? in.wall_factor * mm.k_ms : 0.0;
        return kv::List{{"k_n", in.wall_factor * mm.k_mn}, {"k_s", ks}, {"friction", in.mu_wall}};
      }
      default:
        break;
    }
  }
  return std::nullopt;
}

// Unit suffix of a result key from the parameter's name (k_*: stiffness, c_*: viscosity).
std::string unit_suffix(const std::string& key) {
  if (key.rfind("k_", 0) == 0) return "_n_per_m";
  if (key.rfind("c_", 0) == 0) return "_n_s_per_m";
  if (key == "friction" || key == "limit_damping" || key == "bonded_friction") return "";
  if (key.rfind("gamma", 0) == 0) return "_per_s";
  return "_si";
}

micro::BurgersMacro macro_parameters(const StageContext& ctx, std::string& source) {
  const double t = ctx.api->temperature_c(ctx.h);
  const double given[4] = {ctx.number("E1"), ctx.number("E2"), ctx.number("eta1"), ctx.number("eta2")};
  const auto table = micro::table2(t);
  int n_given = 0;
  for (double g : given) n_given += g > 0;
  if (!table && n_given < 4)
    throw StageError("the run's temperature " + std::to_string(t) +
                     " C is not one of Table 2's (25, 40, 60 C); give all four macro parameters E1, E2 (Pa), "
                     "eta1, eta2 (Pa*s) as stage parameters");
  micro::BurgersMacro m = table ? *table : micro::BurgersMacro{0, 0, 0, 0};
  if (given[0] > 0) m.E1 = given[0];
  if (given[1] > 0) m.E2 = given[1];
  if (given[2] > 0) m.eta1 = given[2];
  if (given[3] > 0) m.eta2 = given[3];
  source = n_given == 4 ? "stage parameters" : (n_given ? "Table 2 with stage overrides" : "Table 2");
  return m;
}

double mortar_diameter(const StageContext& ctx) {
  if (ctx.number("mortar_diameter") > 0) return ctx.number("mortar_diameter");
  const auto v = ctx.array("mortar_diameter");
  if (v.empty() || !(v[0] > 0)) throw StageError("blackboard 'mortar_diameter' is empty or not positive");
  return v[0];
}

struct ContactAssignment {
  static constexpr const char* name = "contact_assignment";
  static constexpr const char* version = "1.1.0";
  static constexpr const char* summary =
      "contact laws per phase pair from the mortar's Burger's parameters (Eq. 1, 2), then bonds the specimen";
  static constexpr const char* reads = "packing";
  static constexpr const char* writes = "contacts,bonds";
  static constexpr creepdem_param_spec params[] = {
      creepdem::number_param("E1", "Pa", 0.0, 0.0, 1e15, "mortar Maxwell modulus (0: Table 2 at the run temperature)"),
      creepdem::number_param("E2", "Pa", 0.0, 0.0, 1e15, "mortar Kelvin modulus (0: Table 2)"),
      creepdem::number_param("eta1", "Pa*s", 0.0, 0.0, 1e20, "mortar Maxwell viscosity (0: Table 2)"),
      creepdem::number_param("eta2", "Pa*s", 0.0, 0.0, 1e20, "mortar Kelvin viscosity (0: Table 2)"),
      creepdem::number_param("mortar_diameter", "m", 0.0, 0.0, 1.0,
                             "L of Eq. 1/2 (0: blackboard 'mortar_diameter' from gradation)"),
      creepdem::number_param("nu_mortar", "1", 0.5, 0.0, 0.5,
                             "mortar Poisson's ratio in Eq. 1/2 (0.5 matches Table 3)"),
      creepdem::number_param("nu_eq2", "1", 0.25, 0.0, 0.5,
                             "Poisson's ratio in Eq. 2's (1+nu) factors (0.25: the aggregate's, Table 3's reading)"),
      creepdem::number_param("aggregate_modulus", "Pa", 55e9, 1.0, 1e15, "aggregate Young's modulus E"),
      creepdem::number_param("aggregate_poisson", "1", 0.25, 0.0, 0.5, "aggregate Poisson's ratio"),
      creepdem::number_param("friction", "1", 0.7, 0.0, 100.0, "friction of mortar contacts (the paper's 0.7)"),
      creepdem::number_param("aggregate_friction", "1", 0.5, 0.0, 100.0, "aggregate-aggregate friction"),
      creepdem::number_param("wall_stiffness_factor", "1", 1.0, 1e-6, 1e6,
                             "platen normal stiffness in units of the mortar-mortar k_mn"),
      creepdem::number_param("wall_friction", "1", 0.5, 0.0, 100.0,
                             "platen friction (0: frictionless; the quasi-static solver needs > 0 for now)"),
      creepdem::number_param("bond", "1", 1.0, 0.0, 1.0, "1: bond the current particle contacts"),
      creepdem::number_param("bond_slip", "1", 0.0, 0.0, 1.0,
                             "0: bonded contacts carry shear without Coulomb slip (the binder); 1: they slip at "
                             "friction |F_n| (PFC's Burger's model)"),
      creepdem::text_param("mortar_mortar_model", "burgers", "contact plugin for mortar-mortar contacts"),
      creepdem::text_param("aggregate_mortar_model", "burgers", "contact plugin for aggregate-mortar contacts"),
      creepdem::text_param("aggregate_aggregate_model", "linear", "contact plugin for aggregate-aggregate contacts"),
      creepdem::text_param("wall_model", "platen",
                           "contact plugin for particle-wall contacts (platen: seated, no preload)"),
      creepdem::text_param("mortar_mortar_params", "", "extra/overriding key=value (SI) for that plugin"),
      creepdem::text_param("aggregate_mortar_params", "", "extra/overriding key=value (SI) for that plugin"),
      creepdem::text_param("aggregate_aggregate_params", "", "extra/overriding key=value (SI) for that plugin"),
      creepdem::text_param("wall_params", "", "extra/overriding key=value (SI) for that plugin"),
  };

  static void run(StageContext& ctx) {
    std::string source;
    Inputs in{macro_parameters(ctx, source),
              mortar_diameter(ctx),
              ctx.number("nu_mortar"),
              ctx.number("nu_eq2"),
              ctx.number("aggregate_modulus"),
              ctx.number("aggregate_poisson"),
              ctx.number("friction"),
              ctx.number("aggregate_friction"),
              ctx.number("wall_stiffness_factor"),
              ctx.number("wall_friction"),
              ctx.number("bond_slip")};

    int model[kPairCount];
    for (int p = 0; p < kPairCount; ++p) {
      const std::string pair = kPairName[p];
      const std::string plugin = ctx.text((pair + "_model").c_str());
      kv::List values;
      try {
        values = kv::parse(ctx.text((pair + "_params").c_str()), pair + "_params");
      } catch (const std::invalid_argument& e) {
        throw StageError(e.what());
      }
      if (auto derived = derive(plugin, Pair(p), in)) {
        kv::merge(*derived, values);
        values = *derived;
      } else if (values.empty()) {
        // Let the host say first whether such a plugin exists at all (its message suggests near names).
        std::string why = "it is a contact plugin";
        if (ctx.api->add_contact_model(ctx.h, plugin.c_str(), 0, nullptr, nullptr) < 0)
          why = ctx.api->last_error(ctx.h);
        throw StageError(pair + "_model '" + plugin + "' (" + why + "): this stage derives parameters only for " +
                         "'burgers' and 'burgers_*' (mortar pairs), 'linear' (every pair) and 'platen' (walls); for others give " +
                         "them as " + pair + "_params: \"key=value, ...\" (SI)");
      }
      try {
        model[p] = ctx.add_contact_model(plugin, values);
      } catch (const StageError& e) {
        throw StageError(pair + " contacts: " + e.what());
      }
      for (const auto& [k, v] : values) ctx.set_result("assigned_" + pair + "_" + k + unit_suffix(k), v);
      ctx.set_result_text("contact_model_" + pair, plugin);
    }
    ctx.check(ctx.api->assign_contacts(ctx.h, 1, 1, model[kMortarMortar], 0), "assign mortar-mortar");
    ctx.check(ctx.api->assign_contacts(ctx.h, 0, 1, model[kAggregateMortar], 0), "assign aggregate-mortar");
    ctx.check(ctx.api->assign_contacts(ctx.h, 0, 0, model[kAggregateAggregate], 0), "assign aggregate-aggregate");
    ctx.check(ctx.api->assign_wall_contacts(ctx.h, 0, model[kWall], 0), "assign aggregate-wall");
    ctx.check(ctx.api->assign_wall_contacts(ctx.h, 1, model[kWall], 0), "assign mortar-wall");

    size_t bonded = 0;
    if (ctx.number("bond") != 0) {
      ctx.api->pair_count(ctx.h);  // creates the contacts with their laws
      bonded = ctx.api->bond_current_contacts(ctx.h);
      ctx.api->reassign_contact_models(ctx.h);  // re-created as bonded: zero force at the current overlap
    } else {
      ctx.api->reassign_contact_models(ctx.h);  // contacts made before this stage take the new laws
    }

    const size_t np = ctx.api->pair_count(ctx.h);  // also re-creates the contacts
    if (np == 0 && ctx.api->last_error(ctx.h)[0]) throw StageError(std::string("pairs: ") + ctx.api->last_error(ctx.h));
    const int32_t* pi = ctx.api->pair_i(ctx.h);
    const int32_t* pj = ctx.api->pair_j(ctx.h);
    const uint8_t* flags = ctx.api->pair_flags(ctx.h);
    const uint8_t* phase = ctx.api->phases(ctx.h);
    size_t count[kPairCount] = {0, 0, 0, 0}, bonded_now = 0;
    for (size_t k = 0; k < np; ++k) {
      if (!(flags[k] & 1)) continue;
      bonded_now += (flags[k] & 2) != 0;
      if (pj[k] < 0) {
        ++count[kWall];
        continue;
      }
      const int a = phase[pi[k]], b = phase[pj[k]];
      ++count[a == 1 && b == 1 ? kMortarMortar : (a == 0 && b == 0 ? kAggregateAggregate : kAggregateMortar)];
    }
    for (int p = 0; p < kPairCount; ++p) ctx.set_result(std::string("contact_count_") + kPairName[p], double(count[p]));
    ctx.set_result("bonded_contact_count", double(bonded_now));
    ctx.set_result("macro_E1_pa", in.macro.E1);
    ctx.set_result("macro_E2_pa", in.macro.E2);
    ctx.set_result("macro_eta1_pa_s", in.macro.eta1);
    ctx.set_result("macro_eta2_pa_s", in.macro.eta2);
    ctx.set_result_text("macro_source", source);
    ctx.set_result("mortar_diameter_m", in.L);
    ctx.set_array("contact_macro",
                  {in.macro.E1, in.macro.E2, in.macro.eta1, in.macro.eta2, in.nu_m, in.E_a, in.nu_a, in.L, in.nu_eq2});
    ctx.log("contact_assignment: " + std::to_string(bonded) + " contacts bonded; macro parameters from " + source);
  }
};

}  // namespace

CREEPDEM_STAGE_PLUGIN(ContactAssignment)
