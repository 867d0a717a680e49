// Reading a run folder as the runner (core/src/runner.cpp) writes it: summary.json, sweep_summary.json,
// curves.csv and resolved.yaml, for a single run, a sweep or a pipeline of pipelines.
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "run_data.hpp"

namespace creepdem::report {
namespace fs = std::filesystem;

size_t Curve::size() const {
  const auto it = columns.find("time_s");
  return it == columns.end() ? 0 : it->second.size();
}

const std::vector<double>& Curve::at(const std::string& column) const {
  const auto it = columns.find(column);
  if (it == columns.end()) throw Error(fmt::format("curve '{}' has no column '{}'", name, column));
  return it->second;
}

bool Member::has_result(const std::string& key) const {
  return summary.contains("results") && summary["results"].is_object() && summary["results"].contains(key);
}

double Member::result(const std::string& key) const {
  if (!has_result(key)) return NAN;
  const Json& v = summary["results"][key];
  return v.is_number() ? v.get<double>() : NAN;
}

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream ss(line);
  while (std::getline(ss, field, ',')) out.push_back(field);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t\r"));
  s.erase(s.find_last_not_of(" \t\r") + 1);
  return s;
}

std::string unquote(std::string s) {
  return s.size() >= 2 && s.front() == '"' && s.back() == '"' ? s.substr(1, s.size() - 2) : s;
}

YAML::Node read_yaml_file(const fs::path& file, std::string& text) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot be read (missing?)", file.string()));
  std::stringstream ss;
  ss << in.rdbuf();
  text = ss.str();
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(fmt::format("{}:{}:{}: malformed YAML: {}", file.string(), e.mark.line + 1, e.mark.column + 1, e.msg));
  }
}

std::string slug_of(const std::string& name) {
  std::string s;
  for (char c : name) s += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return s.empty() ? "study" : s;
}

// Splits a sweep's combined curves ("<member label>/<curve>") among its members.
void distribute_curves(Study& st, std::vector<Curve> combined, const fs::path& file) {
  for (auto& c : combined) {
    Member* owner = nullptr;
    for (auto& m : st.members)
      if (c.name.size() > m.label.size() && c.name.compare(0, m.label.size() + 1, m.label + "/") == 0) owner = &m;
    if (!owner)
      throw Error(fmt::format("{}: curve '{}' belongs to no sweep member (expected '<member>/<curve>')", file.string(), c.name));
    c.name = c.name.substr(owner->label.size() + 1);
    owner->curves.push_back(std::move(c));
  }
}

Study read_study(const fs::path& folder, const std::string& rel) {
  Study st;
  st.folder = folder;
  st.rel_folder = rel;
  if (!fs::exists(folder / "sweep_summary.json") && !fs::exists(folder / "summary.json"))
    throw Error(fmt::format("{}: missing (and no sweep_summary.json): {} is not a creepdem run folder",
                            (folder / "summary.json").string(), folder.string()));
  const fs::path resolved = folder / "resolved.yaml";
  st.resolved = read_yaml_file(resolved, st.resolved_text);
  if (!st.resolved.IsMap()) throw Error(fmt::format("{}: expected a mapping (the resolved pipeline)", resolved.string()));
  if (const YAML::Node sw = st.resolved["sweep"]; sw && sw.IsMap())
    for (const auto& kv : sw) {
      std::vector<std::string> values;
      if (kv.second.IsSequence())
        for (const auto& v : kv.second) values.push_back(v.as<std::string>());
      st.sweep_axes.emplace_back(kv.first.as<std::string>(), values);
    }

  const fs::path sweep_file = folder / "sweep_summary.json";
  if (fs::exists(sweep_file)) {
    st.sweep = true;
    const Json js = read_json_file(sweep_file);
    if (!js.is_object() || !js.contains("members") || !js["members"].is_array())
      throw Error(fmt::format("{}: expected an object with a 'members' list", sweep_file.string()));
    st.name = js.value("pipeline", folder.filename().string());
    st.wall_s = js.contains("wall_s") && js["wall_s"].is_number() ? js["wall_s"].get<double>() : 0;
    for (const auto& mj : js["members"]) {
      if (!mj.is_object() || !mj.contains("member") || !mj["member"].is_string() || !mj.contains("summary"))
        throw Error(fmt::format("{}: each member needs 'member' (its folder) and 'summary'", sweep_file.string()));
      Member m;
      m.label = mj["member"].get<std::string>();
      m.folder = folder / m.label;
      m.summary = mj["summary"];
      if (mj.contains("overrides") && mj["overrides"].is_object())
        for (const auto& [k, v] : mj["overrides"].items()) m.overrides.emplace_back(k, v.is_string() ? v.get<std::string>() : v.dump());
      st.members.push_back(std::move(m));
    }
    const fs::path combined = folder / "curves.csv";
    if (fs::exists(combined)) {
      distribute_curves(st, read_curve_file(combined), combined);
    } else {
      for (auto& m : st.members) m.curves = read_curve_file(m.folder / "curves.csv");
    }
  } else {
    const fs::path summary_file = folder / "summary.json";
    Member m;
    m.folder = folder;
    m.summary = read_json_file(summary_file);
    if (!m.summary.is_object()) throw Error(fmt::format("{}: expected a JSON object", summary_file.string()));
    st.name = m.summary.value("pipeline", folder.filename().string());
    if (m.summary.contains("provenance") && m.summary["provenance"].is_object() &&
        m.summary["provenance"].contains("wall_s") && m.summary["provenance"]["wall_s"].is_number())
      st.wall_s = m.summary["provenance"]["wall_s"].get<double>();
    m.curves = read_curve_file(folder / "curves.csv");
    st.members.push_back(std::move(m));
  }
  return st;
}

void read_studies(const fs::path& dir, const std::string& rel, const Json& index, const fs::path& index_file,
                  std::vector<Study>& out) {
  if (!index["studies"].is_array()) throw Error(fmt::format("{}: 'studies' must be a list", index_file.string()));
  for (const auto& sj : index["studies"]) {
    if (!sj.is_object() || !sj.contains("folder") || !sj["folder"].is_string())
      throw Error(fmt::format("{}: each study needs a 'folder'", index_file.string()));
    const std::string folder = sj["folder"].get<std::string>();
    const std::string sub_rel = rel.empty() ? folder : rel + "/" + folder;
    const fs::path sub = dir / folder;
    // A study may itself be a pipeline of pipelines: its studies join the list.
    if (!fs::exists(sub / "sweep_summary.json") && fs::exists(sub / "summary.json")) {
      const Json sub_index = read_json_file(sub / "summary.json");
      if (sub_index.is_object() && sub_index.contains("studies")) {
        read_studies(sub, sub_rel, sub_index, sub / "summary.json", out);
        continue;
      }
    }
    out.push_back(read_study(sub, sub_rel));
    if (sj.contains("wall_s") && sj["wall_s"].is_number() && out.back().wall_s == 0) out.back().wall_s = sj["wall_s"].get<double>();
  }
}

}  // namespace

// Our own reader rather than the strict creepdem::read_curves: a report must not be lost at the end of a long
// run because a run wrote a header-only file (no curve) or repeated a sample time; both are fine to draw.
// Malformed files (missing columns, wrong field counts, text or NaN for a number) are still errors.
std::vector<Curve> read_curve_file(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot be read (missing?)", file.string()));
  std::string line;
  int lineno = 0;
  auto skip = [](const std::string& l) { const std::string t = trim(l); return t.empty() || t[0] == '#'; };
  bool got = false;
  while (!got && std::getline(in, line)) ++lineno, got = !skip(line);
  if (!got) throw Error(fmt::format("{}: empty (expected a header line)", file.string()));
  if (lineno == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte order mark
  std::vector<std::string> header = split_csv_line(line);
  for (auto& h : header) h = unquote(trim(h));
  for (const char* need : {"curve", "time_s", "stress_mpa", "temperature_c", "strain"})
    if (std::find(header.begin(), header.end(), need) == header.end())
      throw Error(fmt::format("{}:1: header has no column '{}' (expected curve,time_s,stress_mpa,temperature_c,strain)",
                              file.string(), need));
  const size_t name_col = size_t(std::find(header.begin(), header.end(), "curve") - header.begin());
  std::vector<Curve> curves;
  std::map<std::string, size_t> index;
  while (std::getline(in, line)) {
    ++lineno;
    if (skip(line)) continue;
    const auto fields = split_csv_line(line);
    if (fields.size() != header.size())
      throw Error(fmt::format("{}:{}: {} fields, the header has {}", file.string(), lineno, fields.size(), header.size()));
    const std::string name = unquote(trim(fields[name_col]));
    auto [it, fresh] = index.emplace(name, curves.size());
    if (fresh) curves.push_back(Curve{name, {}});
    Curve& c = curves[it->second];
    for (size_t k = 0; k < header.size(); ++k) {
      if (k == name_col) continue;
      const std::string f = trim(fields[k]);
      char* end = nullptr;
      const double v = std::strtod(f.c_str(), &end);
      if (f.empty() || *end != '\0' || !std::isfinite(v))
        throw Error(fmt::format("{}:{}: column '{}': '{}' is not a finite number", file.string(), lineno, header[k], f));
      c.columns[header[k]].push_back(v);
    }
  }
  return curves;
}

Run read_run(const fs::path& dir) {
  Run run;
  run.dir = dir;
  if (!fs::is_directory(dir)) throw Error(fmt::format("{}: not a folder (expected a creepdem run folder)", dir.string()));
  const fs::path top = dir / "summary.json";
  if (!fs::exists(dir / "sweep_summary.json") && fs::exists(top)) {
    const Json index = read_json_file(top);
    if (index.is_object() && index.contains("studies")) {
      run.of_studies = true;
      run.name = index.value("pipeline", dir.filename().string());
      run.wall_s = index.contains("wall_s") && index["wall_s"].is_number() ? index["wall_s"].get<double>() : 0;
      std::string text;
      run.resolved = read_yaml_file(dir / "resolved.yaml", text);
      read_studies(dir, "", index, top, run.studies);
    }
  }
  if (!run.of_studies) {
    run.studies.push_back(read_study(dir, ""));
    run.name = run.studies[0].name;
    run.resolved = run.studies[0].resolved;
    run.wall_s = run.studies[0].wall_s;
  }
  // Page names: from the study folder (unique within a run), else the pipeline name.
  std::set<std::string> used = {"index", "full", "style"};
  for (auto& st : run.studies) {
    std::string base = slug_of(st.rel_folder.empty() ? st.name : st.rel_folder);
    std::string s = base;
    for (int k = 2; !used.insert(s).second; ++k) s = fmt::format("{}_{}", base, k);
    st.slug = s;
  }
  return run;
}

}  // namespace creepdem::report
