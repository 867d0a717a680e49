#include <creepdem/runner.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>

#include "html.hpp"
#include "provenance.hpp"
#include "trends.hpp"

namespace creepdem::report {

namespace {

std::string get_text(const Json& j, std::initializer_list<const char*> path) {
  const Json* p = &j;
  for (const char* k : path) {
    if (!p->is_object() || !p->contains(k)) return "";
    p = &(*p)[k];
  }
  if (p->is_string()) return p->get<std::string>();
  if (p->is_number_integer()) return std::to_string(p->get<long long>());
  if (p->is_number()) return num(p->get<double>());
  return p->is_null() ? "" : p->dump();
}

// One value when every member agrees, else each member's value.
std::string across(const Study& st, const std::function<std::string(const Member&)>& get) {
  std::set<std::string> distinct;
  for (const auto& m : st.members) distinct.insert(get(m));
  if (distinct.size() == 1) {
    const std::string v = *distinct.begin();
    return v.empty() ? "unknown" : esc(v) + (st.members.size() > 1 ? " (every member)" : "");
  }
  std::string s;
  for (const auto& m : st.members) s += (s.empty() ? "" : "; ") + esc(get(m)) + " (" + esc(m.label) + ")";
  return s;
}

std::string link(const Study& st, const Member& m, const std::string& file) {
  std::string rel = st.rel_folder;
  if (st.sweep) rel += (rel.empty() ? "" : "/") + m.label;
  return fmt::format("<a href=\"../{}\">{}</a>", url((rel.empty() ? "" : rel + "/") + file), esc(file));
}

}  // namespace

std::string wall_text(double s) {
  if (!std::isfinite(s) || s <= 0) return s == 0 ? "0 s" : "unknown";
  const long t = std::lround(s);
  std::string hms = t >= 3600 ? fmt::format("{} h {:02d} min", t / 3600, int(t / 60 % 60))
                  : t >= 60   ? fmt::format("{} min {:02d} s", t / 60, int(t % 60))
                              : "";
  return hms.empty() ? fmt::format("{:.3g} s", s) : fmt::format("{:.1f} s ({})", s, hms);
}

std::string study_provenance(const Study& st) {
  const Member& first = st.members.front();
  std::string h = "<h2>Provenance</h2>\n<dl class=\"prov\">\n";
  auto row = [&](const std::string& k, const std::string& v) { h += "<dt>" + esc(k) + "</dt><dd>" + v + "</dd>\n"; };
  row("pipeline", esc(st.name) + " (" + esc(get_text(first.summary, {"source"})) + ")");
  row("creepdem commit", across(st, [](const Member& m) { return get_text(m.summary, {"provenance", "creepdem_commit"}); }));
  row("machine", across(st, [](const Member& m) { return get_text(m.summary, {"provenance", "machine"}); }));
  row("threads", across(st, [](const Member& m) { return get_text(m.summary, {"provenance", "threads"}); }));
  row("seed", across(st, [](const Member& m) { return get_text(m.summary, {"seed"}); }));
  row("temperature (°C)", across(st, [](const Member& m) { return get_text(m.summary, {"temperature_c"}); }));
  row("fidelity", across(st, [](const Member& m) { return get_text(m.summary, {"fidelity"}); }));
  if (st.sweep) {
    std::string axes;
    for (const auto& [k, vs] : st.sweep_axes) {
      std::string v;
      for (const auto& x : vs) v += (v.empty() ? "" : ", ") + x;
      axes += (axes.empty() ? "" : "; ") + esc(k) + " = [" + esc(v) + "]";
    }
    row("sweep", axes.empty() ? std::to_string(st.members.size()) + " members" : axes);
  }
  row("wall time", esc(wall_text(st.wall_s)) + (st.sweep ? fmt::format(" for {} members", st.members.size()) : ""));
  row("specimen", across(st, [](const Member& m) {
    return fmt::format("{} particles, {} clumps, {} contacts, mass scale {}", get_text(m.summary, {"specimen", "particles"}),
                       get_text(m.summary, {"specimen", "clumps"}), get_text(m.summary, {"specimen", "contacts"}),
                       get_text(m.summary, {"specimen", "mass_scale"}));
  }));
  h += "</dl>\n";

  // Stages: plugin and version (the first member; a differing version in another member is flagged).
  h += "<h3>Stages, plugins and versions</h3>\n<table>\n<tr><th>#</th><th>stage</th><th>plugin</th><th>version</th><th>wall time</th></tr>\n";
  if (first.summary.contains("stages") && first.summary["stages"].is_array()) {
    size_t k = 0;
    for (const auto& s : first.summary["stages"]) {
      std::string version = get_text(s, {"version"});
      for (const auto& m : st.members)
        if (m.summary.contains("stages") && m.summary["stages"].is_array() && k < m.summary["stages"].size() &&
            get_text(m.summary["stages"][k], {"version"}) != version)
          version += " (other versions in some members)";
      std::string wall = esc(wall_text(s.contains("wall_s") && s["wall_s"].is_number() ? s["wall_s"].get<double>() : NAN));
      if (st.sweep) wall += " (first member)";
      // Prepared once for several runs of the job (RunOptions::specimen_cache): the time is the builder's.
      if (s.contains("from_specimen_cache") && s["from_specimen_cache"].is_boolean() && s["from_specimen_cache"].get<bool>())
        wall += ", specimen cache: built by an earlier run of the job";
      // Taken from a prepared specimen file (--specimen): the time is that of the run that prepared it.
      if (s.contains("from_specimen") && s["from_specimen"].is_string())
        wall += ", prepared specimen " + esc(s["from_specimen"].get<std::string>()) + ": built by the run that wrote it";
      h += fmt::format("<tr><td class=\"num\">{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{}</td></tr>\n", ++k,
                       esc(get_text(s, {"name"})), esc(get_text(s, {"plugin"})), esc(version), wall);
    }
  }
  h += "</table>\n";

  if (st.sweep) {
    h += "<h3>Sweep members</h3>\n<table>\n<tr><th>member</th><th>sweep values</th><th>seed</th><th>wall time</th><th>particles</th>"
         "<th>contacts</th><th>files</th></tr>\n";
    for (const auto& m : st.members) {
      std::string ov;
      for (const auto& [k, v] : m.overrides) ov += (ov.empty() ? "" : ", ") + k + " = " + v;
      const double wall = m.summary.contains("provenance") && m.summary["provenance"].is_object() &&
                                  m.summary["provenance"].contains("wall_s") && m.summary["provenance"]["wall_s"].is_number()
                              ? m.summary["provenance"]["wall_s"].get<double>()
                              : NAN;
      h += fmt::format("<tr><td>{}</td><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td>"
                       "<td class=\"num\">{}</td><td>{} · {}</td></tr>\n",
                       esc(m.label), esc(ov), esc(get_text(m.summary, {"seed"})), esc(wall_text(wall)),
                       esc(get_text(m.summary, {"specimen", "particles"})), esc(get_text(m.summary, {"specimen", "contacts"})),
                       link(st, m, "summary.json"), link(st, m, "log.txt"));
    }
    h += "</table>\n";
  } else {
    h += "<p>Files: " + link(st, first, "summary.json") + " · " + link(st, first, "curves.csv") + " · " +
         link(st, first, "log.txt") + " · " + link(st, first, "resolved.yaml") + "</p>\n";
  }
  h += "<details><summary>Resolved pipeline (resolved.yaml: every default filled in)</summary>\n<pre>" + esc(st.resolved_text) +
       "</pre>\n</details>\n";
  return h;
}

std::string run_provenance(const Run& run, const std::string& generated_at) {
  std::set<std::string> commits, machines;
  size_t members = 0;
  for (const auto& st : run.studies)
    for (const auto& m : st.members) {
      commits.insert(get_text(m.summary, {"provenance", "creepdem_commit"}));
      machines.insert(get_text(m.summary, {"provenance", "machine"}));
      ++members;
    }
  auto joined = [](const std::set<std::string>& s) {
    std::string o;
    for (const auto& x : s) o += (o.empty() ? "" : "; ") + esc(x.empty() ? "unknown" : x);
    return o;
  };
  std::string h = "<h2>Provenance</h2>\n<dl class=\"prov\">\n";
  h += "<dt>run folder</dt><dd><code>" + esc(run.dir.string()) + "</code></dd>\n";
  h += "<dt>creepdem commit of the runs</dt><dd>" + joined(commits) + "</dd>\n";
  h += "<dt>machine</dt><dd>" + joined(machines) + "</dd>\n";
  h += fmt::format("<dt>simulations</dt><dd>{} in {} stud{}</dd>\n", members, run.studies.size(), run.studies.size() == 1 ? "y" : "ies");
  h += "<dt>wall time</dt><dd>" + esc(wall_text(run.wall_s)) + "</dd>\n";
  h += "<dt>report generated</dt><dd>" + esc(generated_at) + " by creepdem " + esc(build_commit()) + "</dd>\n";
  h += "</dl>\n<p>Each study's page has its seeds, plugins and versions, and resolved pipeline.</p>\n";
  return h;
}

}  // namespace creepdem::report
