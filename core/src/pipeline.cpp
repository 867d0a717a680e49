#include <creepdem/curves.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/pipeline.hpp>
#include <creepdem/units.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace creepdem {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kTopKeys = {"name", "description", "settings", "fidelity", "stages",
                                           "sweep", "studies", "report", "discrepancy"};
const std::vector<std::string> kSettingsKeys = {"seed", "temperature_c", "fidelity", "quasi_static_spin_tie"};
const std::vector<std::string> kFidelities = {"quick", "default", "full"};

std::string at(const fs::path& file, const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? fmt::format("{}:{}", file.string(), m.line + 1) : file.string();
}

std::string list(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

const char* kind_of(const YAML::Node& n) {
  return n.IsSequence() ? "list" : n.IsMap() ? "mapping" : n.IsNull() ? "null" : "text";
}

// The text of a node that must be a single value (a name, a key, a file); lists and mappings are refused
// where they were written instead of escaping as yaml-cpp conversion errors.
std::string text_at(const fs::path& file, const YAML::Node& n, const std::string& what) {
  if (!n.IsScalar())
    throw Error(fmt::format("{}: '{}' must be a single value, got a {}", at(file, n), what, kind_of(n)));
  return n.Scalar();
}

// yaml-cpp keeps both entries of a repeated key and answers lookups with the first: a second 'stages' would
// be silently ignored. Refused anywhere in the file.
void check_no_duplicate_keys(const fs::path& file, const YAML::Node& n, int depth = 0) {
  // An alias inside its own anchor makes the tree cyclic; no pipeline nests anywhere near this deep.
  if (depth > 64)
    throw Error(fmt::format("{}: nesting deeper than 64 levels (an alias inside its own anchor?)", at(file, n)));
  if (n.IsSequence()) {
    for (const auto& item : n) check_no_duplicate_keys(file, item, depth + 1);
  } else if (n.IsMap()) {
    std::set<std::string> keys;
    for (const auto& kv : n) {
      if (kv.first.IsScalar() && !keys.insert(kv.first.Scalar()).second)
        throw Error(fmt::format("{}: key '{}' appears twice in the same mapping (yaml-cpp would silently use the "
                                "first); remove one",
                                at(file, kv.first), kv.first.Scalar()));
      check_no_duplicate_keys(file, kv.second, depth + 1);
    }
  }
}

void check_keys(const fs::path& file, const YAML::Node& map, const std::vector<std::string>& allowed,
                const std::string& what) {
  for (const auto& kv : map) {
    if (!kv.first.IsScalar())
      throw Error(fmt::format("{}: unknown key (a {}) in {}; expected one of: {}", at(file, kv.first),
                              kind_of(kv.first), what, list(allowed)));
    const std::string key = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      const std::string hint = nearest_name(key, allowed);
      throw Error(fmt::format("{}: unknown key '{}' in {}{}; expected one of: {}", at(file, kv.first), key, what,
                              hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint), list(allowed)));
    }
  }
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

// The number a scalar node spells in full (NaN when it is not one, or not a scalar).
double scalar_number(const YAML::Node& n) {
  const std::string t = n.IsScalar() ? n.Scalar() : std::string();
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  return t.empty() || *end ? NAN : v;
}

std::vector<std::string> split_names(const char* s) {
  std::vector<std::string> out;
  if (!s) return out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// Converts a written value into what the schema wants; `where` names file:line and key.
ParamValue convert(const creepdem_param_spec& spec, const std::string& text, const std::string& where) {
  ParamValue v;
  if (spec.type == CREEPDEM_PARAM_TEXT) {
    v.text = text;
    return v;
  }
  std::string lower = text;
  std::transform(lower.begin(), lower.end(), lower.begin(), ::tolower);
  if (lower == "true" || lower == "yes" || lower == "on") return v.number = 1.0, v;
  if (lower == "false" || lower == "no" || lower == "off") return v.number = 0.0, v;
  if (lower == "inf" || lower == "infinity" || lower == ".inf") return v.number = HUGE_VAL, v;
  try {
    auto q = parse_quantity(text, spec.unit ? spec.unit : "");
    if (!q) {
      v.text = text;  // resolve_params reports "must be a number"
      return v;
    }
    v.number = *q;
  } catch (const Error& e) {
    throw Error(fmt::format("{}: parameter '{}': {}", where, spec.name, e.what()));
  }
  return v;
}

// Sets `value` at `path` in the YAML tree (settings.* or stages.<name>.<param>).
void apply_override(const fs::path& file, YAML::Node& root, const std::string& path, const std::string& value,
                    const std::string& origin) {
  const auto dot = path.find('.');
  const std::string head = path.substr(0, dot);
  if (dot == std::string::npos || (head != "settings" && head != "stages"))
    throw Error(fmt::format("{}: override '{}': expected settings.<key> or stages.<stage>.<param>", origin, path));
  if (head == "settings") {  // (load_pipeline has checked that settings is a mapping)
    root["settings"][path.substr(dot + 1)] = value;
    return;
  }
  const std::string rest = path.substr(dot + 1);
  const auto dot2 = rest.find('.');
  if (dot2 == std::string::npos)
    throw Error(fmt::format("{}: override '{}': expected stages.<stage>.<param>", origin, path));
  const std::string stage = rest.substr(0, dot2), param = rest.substr(dot2 + 1);
  std::vector<std::string> names;
  YAML::Node stages = root["stages"];
  if (stages && !stages.IsSequence()) throw Error(fmt::format("{}: 'stages' must be a list", at(file, stages)));
  for (size_t k = 0; stages && k < stages.size(); ++k) {
    YAML::Node s = stages[k];
    if (!s.IsMap())
      throw Error(fmt::format("{}: stage #{} must be a mapping with 'plugin' and 'params'", at(file, s), k + 1));
    const std::string nm = s["name"] ? text_at(file, s["name"], "name")
                                     : (s["plugin"] ? text_at(file, s["plugin"], "plugin") : "");
    names.push_back(nm);
    if (nm == stage) {
      if (s["params"] && !s["params"].IsMap())
        throw Error(fmt::format("{}: 'params' of stage '{}' must be a mapping", at(file, s["params"]), nm));
      s["params"][param] = value;
      return;
    }
  }
  const std::string hint = nearest_name(stage, names);
  throw Error(fmt::format("{}: override '{}': no stage named '{}' in {}{}; stages: {}", origin, path, stage,
                          file.string(), hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint), list(names)));
}


// The `discrepancy:` section: files exist, the calibration curves are curves of the measured file, and at
// least one curve is left to hold out (the gain is measured there).
void parse_discrepancy(const fs::path& file, const YAML::Node& d, DiscrepancySpec& out) {
  if (!d.IsMap())
    throw Error(fmt::format("{}: 'discrepancy' must be a mapping with measured, base and calibrate_on", at(file, d)));
  check_keys(file, d, {"measured", "base", "calibrate_on", "iterations", "tolerance"}, "discrepancy");
  for (const char* key : {"measured", "base", "calibrate_on"})
    if (!d[key]) throw Error(fmt::format("{}: discrepancy.{} is missing", at(file, d), key));
  out.present = true;
  out.measured_text = text_at(file, d["measured"], "discrepancy.measured");
  out.base_text = text_at(file, d["base"], "discrepancy.base");
  out.measured = file.parent_path() / out.measured_text;
  out.base = file.parent_path() / out.base_text;
  for (const auto& [key, path] : {std::pair{"measured", out.measured}, std::pair{"base", out.base}}) {
    std::error_code ec;
    if (!fs::is_regular_file(path, ec))
      throw Error(fmt::format("{}: discrepancy.{}: cannot read {}", at(file, d[key]), key, path.string()));
  }
  const YAML::Node cal = d["calibrate_on"];
  if (!cal.IsSequence() || cal.size() == 0)
    throw Error(fmt::format("{}: discrepancy.calibrate_on must be a non-empty list of curve names", at(file, cal)));
  for (const auto& c : cal) out.calibrate_on.push_back(text_at(file, c, "discrepancy.calibrate_on entry"));
  if (d["iterations"]) {
    const std::string t = scalar_text(d["iterations"]);
    char* end = nullptr;
    const long v = std::strtol(t.c_str(), &end, 10);
    if (t.empty() || *end || v < 1 || v > 20)
      throw Error(fmt::format("{}: discrepancy.iterations = '{}': expected an integer in [1, 20]", at(file, d["iterations"]), t));
    out.iterations = int(v);
  }
  if (d["tolerance"]) {
    const double v = scalar_number(d["tolerance"]);
    if (!(v > 0 && v < 1))
      throw Error(fmt::format("{}: discrepancy.tolerance = '{}': expected a number in (0, 1)", at(file, d["tolerance"]),
                              scalar_text(d["tolerance"])));
    out.tolerance = v;
  }
  const auto curves = read_curves(out.measured);
  std::vector<std::string> names;
  for (const auto& c : curves) names.push_back(c.name);
  for (size_t k = 0; k < out.calibrate_on.size(); ++k)
    if (std::find(names.begin(), names.end(), out.calibrate_on[k]) == names.end())
      throw Error(fmt::format("{}: discrepancy.calibrate_on: '{}' is not a curve of {} (its curves: {})",
                              at(file, cal[k]), out.calibrate_on[k], out.measured.string(), list(names)));
  if (std::all_of(names.begin(), names.end(), [&](const std::string& n) {
        return std::find(out.calibrate_on.begin(), out.calibrate_on.end(), n) != out.calibrate_on.end();
      }))
    throw Error(fmt::format("{}: discrepancy.calibrate_on names every curve of {}: leave at least one out, where "
                            "the gain is measured",
                            at(file, cal), out.measured.string()));
}

}  // namespace

std::pair<std::string, std::string> parse_override(const std::string& arg) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 > arg.size())
    throw Error(fmt::format("--set '{}': expected key.path=value (e.g. stages.loading.stress=0.8MPa)", arg));
  return {arg.substr(0, eq), arg.substr(eq + 1)};
}

namespace {
Pipeline load_pipeline_checked(const fs::path& file, const PluginRegistry& registry, const Overrides& overrides) {
  YAML::Node root;
  {
    std::ifstream in(file);
    if (!in) throw Error(fmt::format("{}: cannot be read", file.string()));
    try {
      root = YAML::Load(in);
    } catch (const YAML::Exception& e) {
      throw Error(fmt::format("{}:{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg));
    }
  }
  if (!root.IsMap()) throw Error(fmt::format("{}: expected a mapping with name, settings and stages", file.string()));
  check_no_duplicate_keys(file, root);
  check_keys(file, root, kTopKeys, "the pipeline");

  Pipeline p;
  p.file = file;
  p.name = root["name"] ? text_at(file, root["name"], "name") : file.stem().string();
  p.description = root["description"] ? text_at(file, root["description"], "description") : "";
  if (root["report"]) p.report = root["report"];

  // The fidelity level may itself come from an override; apply settings overrides first to learn it.
  // settings must be a mapping before anything reads or overrides a key in it.
  if (root["settings"] && !root["settings"].IsMap())
    throw Error(fmt::format("{}: 'settings' must be a mapping", at(file, root["settings"])));
  std::string fidelity = root["settings"] && root["settings"]["fidelity"]
                             ? text_at(file, root["settings"]["fidelity"], "settings.fidelity")
                             : "default";
  for (const auto& [k, v] : overrides)
    if (k == "settings.fidelity") fidelity = v;
  if (std::find(kFidelities.begin(), kFidelities.end(), fidelity) == kFidelities.end())
    throw Error(fmt::format("{}: settings.fidelity '{}' is not one of: {}", file.string(), fidelity, list(kFidelities)));
  if (root["fidelity"]) {
    if (!root["fidelity"].IsMap()) throw Error(fmt::format("{}: 'fidelity' must map levels to overrides", at(file, root["fidelity"])));
    check_keys(file, root["fidelity"], kFidelities, "fidelity");
    if (YAML::Node level = root["fidelity"][fidelity]) {
      for (const auto& kv : level)
        apply_override(file, root, text_at(file, kv.first, "fidelity." + fidelity + " key"), scalar_text(kv.second),
                       at(file, kv.first));
      p.overrides.emplace_back("(fidelity)", fidelity);
    }
  }
  for (const auto& [k, v] : overrides) {
    apply_override(file, root, k, v, fmt::format("--set {}={}", k, v));
    p.overrides.emplace_back(k, v);
  }

  if (YAML::Node s = root["settings"]) {  // a mapping: checked before the overrides
    check_keys(file, s, kSettingsKeys, "settings");
    try {
      if (s["seed"]) p.seed = s["seed"].as<uint64_t>();
      if (s["temperature_c"]) p.temperature_c = s["temperature_c"].as<double>();
    } catch (const YAML::Exception&) {
      throw Error(fmt::format("{}: settings.seed must be a non-negative integer and settings.temperature_c a number",
                              at(file, s)));
    }
    // Table 2 covers 25-60 C; a NaN or infinite temperature would flow into every temperature-dependent stage.
    if (!std::isfinite(p.temperature_c) || p.temperature_c < -100 || p.temperature_c > 300)
      throw Error(fmt::format("{}: settings.temperature_c = {} must be a finite temperature in C within [-100, 300]",
                              at(file, s["temperature_c"]), p.temperature_c));
    if (YAML::Node tie = s["quasi_static_spin_tie"]) {
      const double v = scalar_number(tie);
      if (!(v >= 0 && v <= 1))
        throw Error(fmt::format("{}: settings.quasi_static_spin_tie = '{}' must be a number within [0, 1] (a fraction "
                                "of each rotation's own stiffness; the solver's default is 1e-4)",
                                at(file, tie), scalar_text(tie)));
      p.quasi_static_spin_tie = v;
    }
  }
  p.fidelity = fidelity;

  if (YAML::Node studies = root["studies"]) {
    if (!studies.IsSequence()) throw Error(fmt::format("{}: 'studies' must be a list of pipeline files", at(file, studies)));
    for (const auto& st : studies) {
      p.studies.push_back(text_at(file, st, "studies entry"));
      // A missing study file is named where it is listed, not only when the runner gets to it.
      std::error_code ec;  // a name the file system refuses (too long, say) is a file that cannot be read too
      if (!fs::exists(file.parent_path() / p.studies.back(), ec))
        throw Error(fmt::format("{}: study '{}' cannot be read (looked for {})", at(file, st), p.studies.back(),
                                (file.parent_path() / p.studies.back()).string()));
    }
  }

  if (YAML::Node d = root["discrepancy"]) {
    parse_discrepancy(file, d, p.discrepancy);
    // The base pipeline is checked now, at this fidelity and seed, so that a typo there fails before any run.
    try {
      load_pipeline(p.discrepancy.base, registry, {{"settings.fidelity", fidelity}});
    } catch (const Error& e) {
      throw Error(fmt::format("{}: discrepancy.base: {}", at(file, d["base"]), e.what()));
    }
  }

  YAML::Node stages = root["stages"];
  if (stages && p.discrepancy.present)
    throw Error(fmt::format("{}: a pipeline with 'discrepancy' runs its base pipeline's stages; it has no 'stages' of its own",
                            at(file, stages)));
  if (!stages && p.studies.empty() && !p.discrepancy.present)
    throw Error(fmt::format("{}: missing 'stages' (a list of stage entries)", file.string()));
  if (stages && !stages.IsSequence()) throw Error(fmt::format("{}: 'stages' must be a list", at(file, stages)));
  std::set<std::string> seen;
  for (size_t k = 0; stages && k < stages.size(); ++k) {
    const YAML::Node s = stages[k];
    const std::string here = at(file, s);
    if (!s.IsMap()) throw Error(fmt::format("{}: stage #{} must be a mapping with 'plugin' and 'params'", here, k + 1));
    check_keys(file, s, {"plugin", "name", "params"}, fmt::format("stage #{}", k + 1));
    if (!s["plugin"]) throw Error(fmt::format("{}: stage #{} has no 'plugin'", here, k + 1));
    StageSpec spec;
    spec.plugin = text_at(file, s["plugin"], "plugin");
    spec.name = s["name"] ? text_at(file, s["name"], "name") : spec.plugin;
    spec.line = s.Mark().line + 1;
    if (!seen.insert(spec.name).second)
      throw Error(fmt::format("{}: two stages are named '{}'; give one a different 'name'", here, spec.name));
    try {
      spec.loaded = &registry.get(spec.plugin, CREEPDEM_KIND_STAGE);
    } catch (const Error& e) {
      throw Error(fmt::format("{}: stage '{}': {}", at(file, s["plugin"]), spec.name, e.what()));
    }
    const auto& info = spec.loaded->info();
    std::string params_where = here;
    if (YAML::Node params = s["params"]) {
      if (!params.IsMap()) throw Error(fmt::format("{}: 'params' of stage '{}' must be a mapping", at(file, params), spec.name));
      params_where = at(file, params);
      for (const auto& kv : params) {
        const std::string key = text_at(file, kv.first, "parameter name");
        const std::string where = fmt::format("{}: stage '{}'", at(file, kv.first), spec.name);
        const int idx = param_index(info, key);
        if (idx < 0) {
          spec.given[key] = ParamValue{};  // resolve_params reports the unknown key with a suggestion
          (void)resolve_params(info, spec.given, where);
        }
        if (!kv.second.IsScalar() && info.params[idx].type == CREEPDEM_PARAM_NUMBER)
          throw Error(fmt::format("{}: parameter '{}' must be a number in {}, got a {}", where, key,
                                  info.params[idx].unit, kv.second.IsSequence() ? "list" : "mapping"));
        spec.given[key] = convert(info.params[idx], scalar_text(kv.second), where);
        // Validate each value where it was written, so the error carries its own line.
        ParamMap one{{key, spec.given[key]}};
        const auto& sp = info.params[idx];
        if (sp.type == CREEPDEM_PARAM_NUMBER) {
          const auto& val = spec.given[key];
          if (!val.number)
            throw Error(fmt::format("{}: parameter '{}' must be a number in {}, got '{}'", where, key, sp.unit,
                                    val.text.value_or("")));
          const double x = *val.number;
          if (std::isnan(x) || x < sp.min_value || x > sp.max_value || (std::isinf(x) && !std::isinf(sp.max_value)))
            throw Error(fmt::format("{}: parameter '{}' = {} {} is out of range [{}, {}]", where, key, x, sp.unit,
                                    sp.min_value, sp.max_value));
        }
      }
    }
    spec.params = resolve_params(info, spec.given, fmt::format("{}: stage '{}'", params_where, spec.name));
    p.stages.push_back(std::move(spec));
  }

  // The chain: each stage's inputs must be written by an earlier stage ("x?" marks an optional input).
  std::set<std::string> provided;
  for (const auto& st : p.stages) {
    for (const auto& need : split_names(st.loaded->info().stage->reads)) {
      if (need.back() == '?') continue;
      if (!provided.count(need)) {
        std::vector<std::string> writers;
        for (const auto& pl : registry.plugins())
          if (pl.is_stage())
            for (const auto& w : split_names(pl.info().stage->writes))
              if (w == need) writers.push_back(pl.name());
        throw Error(fmt::format("{}:{}: stage '{}' (plugin '{}') reads '{}', which no earlier stage writes{}",
                                file.string(), st.line, st.name, st.plugin, need,
                                writers.empty() ? std::string(" (no known plugin writes it)")
                                                : fmt::format(" (add one of: {} before it)", list(writers))));
      }
    }
    for (const auto& w : split_names(st.loaded->info().stage->writes)) provided.insert(w);
  }

  if (YAML::Node sweep = root["sweep"]) {
    if (p.discrepancy.present)
      throw Error(fmt::format("{}: a pipeline with 'discrepancy' cannot have a sweep (sweep its base pipeline instead)",
                              at(file, sweep)));
    if (!sweep.IsMap()) throw Error(fmt::format("{}: 'sweep' must map key paths to lists of values", at(file, sweep)));
    for (const auto& kv : sweep) {
      SweepAxis axis;
      axis.path = kv.first.as<std::string>();
      if (!kv.second.IsSequence() || kv.second.size() == 0)
        throw Error(fmt::format("{}: sweep '{}' must be a non-empty list", at(file, kv.first), axis.path));
      for (const auto& v : kv.second) axis.values.push_back(scalar_text(v));
      // Check each value now by loading once with it: errors then point at the sweep entry.
      p.sweep.push_back(axis);
    }
  }
  return p;
}
}  // namespace

Pipeline load_pipeline(const fs::path& file, const PluginRegistry& registry, const Overrides& overrides) {
  try {
    return load_pipeline_checked(file, registry, overrides);
  } catch (const YAML::Exception& e) {
    // A shape the reader did not foresee (e.g. a list where a value belongs): still the file and line, never
    // an internal error.
    throw Error(e.mark.line >= 0 ? fmt::format("{}:{}: unexpected YAML structure: {}", file.string(), e.mark.line + 1, e.msg)
                                 : fmt::format("{}: unexpected YAML structure: {}", file.string(), e.msg));
  }
}

std::vector<Overrides> sweep_members(const Pipeline& p) {
  std::vector<Overrides> members;
  if (p.sweep.empty()) return members;
  members.push_back({});
  for (const auto& axis : p.sweep) {
    std::vector<Overrides> next;
    for (const auto& m : members)
      for (const auto& v : axis.values) {
        Overrides o = m;
        o.emplace_back(axis.path, v);
        next.push_back(o);
      }
    members.swap(next);
  }
  return members;
}

std::string member_label(const Overrides& member) {
  std::string label;
  for (const auto& [k, v] : member) {
    std::string key = k.substr(k.rfind('.') + 1), val;
    for (char c : v)
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+') val += c;
    label += (label.empty() ? "" : "_") + key + "=" + val;
  }
  return label.empty() ? "base" : label;
}

namespace {
// One stage of resolved.yaml: name, plugin, version and every parameter with its default filled in.
void emit_stage(YAML::Emitter& e, const StageSpec& s) {
  const auto& info = s.loaded->info();
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << s.name;
  e << YAML::Key << "plugin" << YAML::Value << s.plugin;
  e << YAML::Key << "version" << YAML::Value << info.version;
  e << YAML::Key << "params" << YAML::Value << YAML::BeginMap;
  for (int k = 0; k < info.param_count; ++k) {
    const auto& spec = info.params[k];
    e << YAML::Key << spec.name << YAML::Value;
    if (spec.type == CREEPDEM_PARAM_TEXT) e << s.params.texts[k];
    else if (std::isinf(s.params.numbers[k])) e << (s.params.numbers[k] > 0 ? ".inf" : "-.inf");
    else e << fmt::format("{:.17g}", s.params.numbers[k]);
    if (spec.type == CREEPDEM_PARAM_NUMBER && spec.unit && *spec.unit && std::string(spec.unit) != "1")
      e << YAML::Comment(spec.unit);
  }
  e << YAML::EndMap << YAML::EndMap;
}
// The global settings of resolved.yaml (seed, temperature, fidelity).
void emit_settings(YAML::Emitter& e, const Pipeline& p) {
  e << YAML::Key << "settings" << YAML::Value << YAML::BeginMap;
  e << YAML::Key << "seed" << YAML::Value << p.seed;
  e << YAML::Key << "temperature_c" << YAML::Value << p.temperature_c;
  e << YAML::Key << "fidelity" << YAML::Value << p.fidelity;
  if (p.quasi_static_spin_tie)
    e << YAML::Key << "quasi_static_spin_tie" << YAML::Value << fmt::format("{}", *p.quasi_static_spin_tie);
  e << YAML::EndMap;
}
}  // namespace

std::string resolved_yaml(const Pipeline& p) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "name" << YAML::Value << p.name;
  if (!p.description.empty()) e << YAML::Key << "description" << YAML::Value << p.description;
  e << YAML::Key << "source" << YAML::Value << p.file.string();
  emit_settings(e, p);
  if (!p.overrides.empty()) {
    e << YAML::Key << "overrides" << YAML::Value << YAML::BeginSeq;
    for (const auto& [k, v] : p.overrides) e << fmt::format("{}={}", k, v);
    e << YAML::EndSeq;
  }
  e << YAML::Key << "stages" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : p.stages) emit_stage(e, s);
  e << YAML::EndSeq;
  // The report section travels with the results so `creepdem report RUN_DIR` needs nothing else.
  // A default-constructed YAML::Node is "defined" but null; emitting it would swallow the next key.
  if (p.report && !p.report.IsNull()) e << YAML::Key << "report" << YAML::Value << p.report;
  if (!p.sweep.empty()) {
    e << YAML::Key << "sweep" << YAML::Value << YAML::BeginMap;
    for (const auto& a : p.sweep) {
      e << YAML::Key << a.path << YAML::Value << YAML::Flow << YAML::BeginSeq;
      for (const auto& v : a.values) e << v;
      e << YAML::EndSeq;
    }
    e << YAML::EndMap;
  }
  if (p.discrepancy.present) {
    const auto& d = p.discrepancy;
    e << YAML::Key << "discrepancy" << YAML::Value << YAML::BeginMap;
    e << YAML::Key << "measured" << YAML::Value << d.measured_text;
    e << YAML::Key << "base" << YAML::Value << d.base_text;
    e << YAML::Key << "calibrate_on" << YAML::Value << YAML::Flow << d.calibrate_on;
    e << YAML::Key << "iterations" << YAML::Value << d.iterations;
    e << YAML::Key << "tolerance" << YAML::Value << d.tolerance;
    e << YAML::EndMap;
  }
  if (!p.studies.empty()) {
    e << YAML::Key << "studies" << YAML::Value << YAML::BeginSeq;
    for (const auto& st : p.studies) e << st;
    e << YAML::EndSeq;
  }
  e << YAML::EndMap;
  return std::string(e.c_str()) + "\n";
}

std::string stage_prefix_key(const Pipeline& p, size_t last_stage) {
  YAML::Emitter e;
  e << YAML::BeginMap;
  emit_settings(e, p);
  e << YAML::Key << "stages" << YAML::Value << YAML::BeginSeq;
  for (size_t k = 0; k <= last_stage && k < p.stages.size(); ++k) emit_stage(e, p.stages[k]);
  e << YAML::EndSeq << YAML::EndMap;
  return e.c_str();
}

}  // namespace creepdem
