// report.html: the diagnosis for a reader, with figures drawn by gnuplot (data files + a .gp script in
// figures/, PNGs embedded in the HTML as data URIs so the report is one self-contained file). Without
// gnuplot, or if it fails, the report says so in place of the figures; it never fails because of them.
#include <creepdem/atomic_file.hpp>
#include <creepdem/diagnose.hpp>
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

namespace creepdem {
namespace {

namespace fs = std::filesystem;

std::string html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string shell_quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

// A gnuplot string literal (single quotes: no escapes are interpreted except a doubled quote).
std::string gp_string(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

std::string num(double v, const char* fmt_spec = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(fmt_spec), v) : std::string("n/a");
}

std::string base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 | (unsigned char)bytes[i + 2];
    o += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16;
    o += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8;
    o += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return o;
}

std::string read_binary(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

const char* kFigures[] = {"strain.png", "residuals.png", "compliance.png"};

// Data files (one per curve: t, measured, simulated, extended, residuals, compliances) and the script.
std::string write_figure_inputs(const Diagnosis& d, const fs::path& dir) {
  std::string strain = "plot ", resid = "plot ", comp = "plot ";
  for (size_t k = 0; k < d.curves.size(); ++k) {
    const auto& c = d.curves[k];
    std::string data = "# t_s measured simulated extended measured-simulated measured-extended J_measured J_simulated\n";
    for (size_t i = 0; i < c.t.size(); ++i)
      data += fmt::format("{} {} {} {} {} {} {} {}\n", c.t[i], c.measured[i], c.simulated[i], c.extended[i],
                          c.measured[i] - c.simulated[i], c.measured[i] - c.extended[i], c.measured[i] / c.load_mpa,
                          c.simulated[i] / c.load_mpa);
    const std::string file = fmt::format("curve_{}.dat", k);
    write_text_atomic((dir / file).string(), data);
    const std::string label = gp_string(fmt::format("{} ({} MPa, {} C){}", c.name, c.load_mpa, c.temperature_c,
                                                    c.heldout ? ", held out" : ""));
    const std::string sep = k ? ", \\\n     " : "";
    const int lc = int(k % 8) + 1;
    strain += fmt::format("{}'{}' u 1:2 w p pt 7 ps 0.35 lc {} t {}, '' u 1:3 w l lw 2 lc {} dt 2 notitle, "
                          "'' u 1:4 w l lw 2 lc {} notitle",
                          sep, file, lc, label, lc, lc);
    resid += fmt::format("{}'{}' u 1:5 w p pt 7 ps 0.3 lc {} t {}, '' u 1:6 w l lw 1.5 lc {} notitle", sep, file, lc,
                         label, lc);
    comp += fmt::format("{}'{}' u 1:7 w p pt 7 ps 0.3 lc {} t {}, '' u 1:8 w l lw 1.5 lc {} dt 2 notitle", sep, file,
                        lc, label, lc);
  }
  std::string gp = "set terminal pngcairo size 1000,640 font 'Sans,11'\nset grid\nset key outside right top noenhanced\n"
                   "set xlabel 'time [s]'\n";
  gp += fmt::format("set output '{}'\nset title {} noenhanced\nset ylabel 'axial strain'\n{}\n", kFigures[0],
                    gp_string("measured (points), simulated (dashed), extended model " + d.extended.model + " (solid)"),
                    strain);
  gp += fmt::format("set output '{}'\nset title {} noenhanced\nset ylabel 'residual strain'\n{}\n", kFigures[1],
                    gp_string("measured - simulated (points), measured - extended (lines)"), resid);
  gp += fmt::format("set output '{}'\nset title {} noenhanced\nset ylabel 'compliance [1/MPa]'\n{}\n", kFigures[2],
                    gp_string("compliance strain/stress: measured (points), simulated (dashed)"), comp);
  gp += "unset output\n";
  write_text_atomic((dir / "diagnosis.gp").string(), gp);
  return "diagnosis.gp";
}

// Runs gnuplot; returns an empty string on success or the reason the figures are missing.
std::string draw_figures(const Diagnosis& d, const fs::path& dir, const std::string& gnuplot) {
  const std::string script = write_figure_inputs(d, dir);
  if (gnuplot.empty()) return "figures were not requested (no gnuplot command); the data files and the script are in figures/";
  if (std::system(fmt::format("command -v {} >/dev/null 2>&1", shell_quote(gnuplot)).c_str()) != 0)
    return fmt::format("gnuplot ('{}') was not found, so the figures are missing; the data files and the script "
                       "are in figures/ (run gnuplot diagnosis.gp there)",
                       gnuplot);
  const int rc = std::system(fmt::format("cd {} && {} {} >gnuplot.log 2>&1", shell_quote(dir.string()),
                                         shell_quote(gnuplot), script)
                                 .c_str());
  if (rc != 0)
    return fmt::format("gnuplot failed (exit status {}); see figures/gnuplot.log", WIFEXITED(rc) ? WEXITSTATUS(rc) : rc);
  for (const char* f : kFigures)
    if (!fs::exists(dir / f) || fs::file_size(dir / f) == 0)
      return fmt::format("gnuplot did not write figures/{}; see figures/gnuplot.log", f);
  return {};
}

std::string parameter_table(const std::vector<DiagnosisParameter>& ps) {
  std::string s = "<table><tr><th>parameter</th><th>group</th><th>value</th><th>std. error</th><th>unit</th>"
                  "<th>meaning</th></tr>\n";
  for (const auto& p : ps)
    s += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n", html(p.name),
                     html(p.group), num(p.value), num(p.std_error), html(p.unit), html(p.meaning));
  return s + "</table>\n";
}

std::string report_html(const Diagnosis& d, const fs::path& fig_dir, const std::string& figure_note) {
  std::string s = "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>creepdem diagnosis</title>\n"
                  "<style>body{font-family:sans-serif;max-width:1100px;margin:2em auto;line-height:1.4}"
                  "table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #bbb;padding:3px 8px;"
                  "text-align:left}th{background:#eee}.note{background:#fff4d0;padding:.6em;border:1px solid #e0c060}"
                  "img{max-width:100%}</style></head><body>\n";
  s += fmt::format("<h1>Diagnosis: {}</h1>\n<p>confidence {:.3f} &middot; measured: {} &middot; simulated: {} "
                   "&middot; {} curves, {} samples</p>\n",
                   html(d.cause), d.confidence, html(d.measured_label), html(d.simulated_label), d.curves.size(),
                   d.samples);
  s += "<h2>Evidence</h2>\n<ul>\n";
  for (const auto& e : d.evidence) s += "<li>" + html(e) + "</li>\n";
  s += "</ul>\n<h2>Errors and gain</h2>\n<table><tr><th></th><th>RMSE (strain)</th><th>held-out RMSE</th></tr>\n";
  s += fmt::format("<tr><td>simulation</td><td>{} ({:.2f}% of the strain, {:.2f} x noise)</td><td>{}</td></tr>\n",
                   num(d.base.rmse), 100 * d.base.rmse_relative, d.base.rmse_over_noise, num(d.base.rmse_heldout));
  s += fmt::format("<tr><td>extended: {}</td><td>{}</td><td>{}</td></tr>\n</table>\n", html(d.extended.model),
                   num(d.extended.rmse_fit), num(d.extended.rmse_heldout));
  s += fmt::format("<p>gain on held-out curves: <b>{}</b> &mdash; {}</p>\n",
                   d.gain ? fmt::format("{:.3f}", *d.gain) : std::string("none claimed"), html(d.gain_note));
  s += fmt::format("<p>held out: {}</p>\n", html(d.extended.heldout_on));
  s += "<h2>Figures</h2>\n";
  if (!figure_note.empty()) {
    s += "<p class=\"note\">" + html(figure_note) + "</p>\n";
  } else {
    for (const char* f : kFigures)
      s += fmt::format("<p><img alt=\"{}\" src=\"data:image/png;base64,{}\"></p>\n", f,
                       base64(read_binary(fig_dir / f)));
  }
  s += fmt::format("<h2>Extended model: {}</h2>\n<p>{}</p>\n<p>fitted on {}</p>\n", html(d.extended.model),
                   html(d.extended.description), html(d.extended.fitted_on));
  s += parameter_table(d.extended.parameters);
  s += "<h2>Candidates</h2>\n<table><tr><th>cause</th><th>model</th><th>parameters</th><th>score</th>"
       "<th>&Delta;BIC</th><th>explained (noise var.)</th><th>RMSE fit</th><th>RMSE held out</th></tr>\n";
  for (const auto& c : d.candidates)
    s += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>"
                     "</tr>\n",
                     html(c.cause), html(c.model), c.parameters, num(c.score, "{:.3g}"), num(c.delta_bic, "{:.1f}"),
                     num(c.explained, "{:.3f}"), num(c.rmse_fit), num(c.rmse_heldout));
  s += "</table>\n<h2>Residual statistics</h2>\n<table><tr><th>statistic</th><th>value</th><th>meaning</th></tr>\n";
  for (const auto& st : d.statistics)
    s += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td></tr>\n", html(st.key), num(st.value), html(st.meaning));
  s += fmt::format("</table>\n<p>noise model: sd<sup>2</sup> = {:.3g}<sup>2</sup> + ({:.3g} strain)<sup>2</sup>, "
                   "from {} second differences</p>\n</body></html>\n",
                   d.noise.abs, d.noise.rel, d.noise.samples);
  return s;
}

}  // namespace

void write_diagnosis(const Diagnosis& d, const fs::path& out_dir, const DiagnoseOptions& options) {
  std::error_code ec;
  fs::create_directories(out_dir / "figures", ec);
  if (ec) throw Error(fmt::format("output folder {} cannot be created: {}", out_dir.string(), ec.message()));
  write_text_atomic((out_dir / "diagnosis.json").string(), diagnosis_json(d));
  const fs::path fig = out_dir / "figures";
  const std::string note = draw_figures(d, fig, options.gnuplot);
  write_text_atomic((out_dir / "report.html").string(), report_html(d, fig, note));
}

}  // namespace creepdem
