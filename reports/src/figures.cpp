// Figures drawn by gnuplot from our own curves. Each figure keeps its data (.dat) and script (.gp) beside
// the PNG and SVG, so it can be redrawn or restyled without creepdem.
#include <creepdem/atomic_file.hpp>
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "columns.hpp"
#include "figures.hpp"
#include "html.hpp"
#include "process.hpp"

namespace creepdem::report {
namespace fs = std::filesystem;

namespace {

struct Series {
  std::string legend;
  std::vector<double> x, y;
  bool reference = false;
  size_t kept = 0;
  bool points = false;  // drawn as points (measured data) rather than a line
};

// Text inside a gnuplot single-quoted string: a quote is written twice.
std::string gq(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("''") : std::string(1, c);
  return o + "'";
}

std::string read_text(const fs::path& p, size_t max_chars) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string s = ss.str();
  if (s.size() > max_chars) s = s.substr(0, max_chars) + "\n...";
  return s;
}

bool selected(const std::vector<std::string>& globs, const std::string& name) {
  return std::any_of(globs.begin(), globs.end(), [&](const std::string& g) { return glob_match(g, name); });
}

// The points of one curve that can be drawn: both values finite (and positive on a log axis).
Series series_of(const Curve& c, const FigureSpec& f, std::string legend, bool reference) {
  Series s{std::move(legend), {}, {}, reference, 0, false};
  const auto xs = column_values(c, f.x);
  const auto ys = column_values(c, f.y);
  for (size_t k = 0; k < xs.size(); ++k) {
    const double x = xs[k] * f.x_scale, y = ys[k] * f.y_scale;
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    if ((f.log_x && x <= 0) || (f.log_y && y <= 0)) continue;
    s.x.push_back(x), s.y.push_back(y);
  }
  return s;
}

// "003_stress=0.8MPa" -> "stress=0.8MPa": the running number only orders the folders.
std::string member_legend(const std::string& label) {
  static const std::regex numbered("^[0-9]+_(.+)$");
  std::smatch m;
  return std::regex_match(label, m, numbered) ? m[1].str() : label;
}

const char* kColors[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#8C564B", "#7F7F7F"};

std::string gnuplot_script(const FigureSpec& f, const Study& st, const std::string& stem, const std::vector<Series>& series) {
  std::string s;
  s += fmt::format("# creepdem report, study '{}', figure '{}': {}\n", st.name, f.id, f.title);
  s += fmt::format("# Redraw with:  gnuplot {}.gp   (in this folder; the data is in {}.dat, one block per curve)\n", stem, stem);
  s += fmt::format("if (!exists(\"png_out\")) png_out = {}\n", gq(stem + ".png"));
  s += fmt::format("if (!exists(\"svg_out\")) svg_out = {}\n", gq(stem + ".svg"));
  s += "set encoding utf8\n";
  s += "set terminal pngcairo size 960,600 font 'DejaVu Sans,12' noenhanced\n";
  s += "set output png_out\n";
  s += fmt::format("set title {}\n", gq(f.title));
  s += fmt::format("set xlabel {}\n", gq(f.x_label.empty() ? column_label(f.x) : f.x_label));
  s += fmt::format("set ylabel {}\n", gq(f.y_label.empty() ? column_label(f.y) : f.y_label));
  s += "set grid lc rgb '#dddddd' lw 1\nset border 3 lc rgb '#444444'\nset tics nomirror out\n";
  s += "set format x '%g'\nset format y '%g'\nset offsets graph 0, 0, graph 0.05, 0\n";
  s += series.size() > 6 ? "set key outside right top Left reverse\n" : "set key top left Left reverse box lc rgb '#cccccc' opaque\n";
  if (!f.log_x) s += "set autoscale xfix\n";  // the x axis ends where the data ends (no empty margin after 3 h)
  if (f.log_x) s += "set logscale x\n";
  if (f.log_y) s += "set logscale y\n";
  for (size_t k = 0; k < series.size(); ++k) {
    if (series[k].reference)
      s += fmt::format("set style line {} lc rgb '#000000' lw 2 dt 2 pt 6 ps 0.8\n", k + 1);
    else
      s += fmt::format("set style line {} lc rgb '{}' lw 2 dt {} pt {} ps 0.6\n", k + 1, kColors[k % 8], 1 + (k / 8) % 4, 7 + 2 * ((k / 8) % 3));
  }
  s += "plot ";
  for (size_t k = 0; k < series.size(); ++k) {
    s += fmt::format("{}{} index {} using 1:2 with {} ls {} title {}", k ? ", \\\n     " : "", k ? "''" : gq(stem + ".dat"), k,
                     series[k].reference ? "linespoints" : series[k].points ? "points" : "lines", k + 1, gq(series[k].legend));
  }
  s += "\nset terminal svg size 960,600 font 'DejaVu Sans,12' noenhanced dynamic\nset output svg_out\nreplot\nunset output\n";
  return s;
}

fs::path find_reference(const std::string& file, const std::vector<fs::path>& dirs) {
  if (fs::path(file).is_absolute()) return fs::exists(file) ? fs::path(file) : fs::path();
  for (const auto& d : dirs)
    if (!d.empty() && fs::exists(d / file)) return d / file;
  return {};
}

}  // namespace

std::vector<size_t> thin_for_plot(const std::vector<double>& x, const std::vector<double>& y, double rx, double ry, double eps) {
  std::vector<size_t> keep;
  if (x.empty()) return keep;
  keep.push_back(0);
  const double dx = rx > 0 ? eps * rx : 0, dy = ry > 0 ? eps * ry : 0;
  for (size_t k = 1; k + 1 < x.size(); ++k) {
    const size_t j = keep.back();
    if (std::fabs(x[k] - x[j]) > dx || std::fabs(y[k] - y[j]) > dy) keep.push_back(k);
  }
  if (x.size() > 1) keep.push_back(x.size() - 1);
  return keep;
}

std::string render_figure(const FigureSpec& f, const Study& st, const std::string& stem, const FigureContext& ctx) {
  std::string html = fmt::format("<figure id=\"{}\">\n", esc(stem));
  std::vector<Series> series;
  std::vector<std::string> problems;
  size_t members_used = 0;
  // Our curves: "<member>/<curve>" in a sweep, the curve name in a single run.
  std::set<std::string> curve_names;
  for (const auto& m : st.members)
    for (const auto& c : m.curves)
      if (selected(f.curves, st.sweep ? m.label + "/" + c.name : c.name)) curve_names.insert(c.name);
  for (const auto& m : st.members) {
    bool used = false;
    for (const auto& c : m.curves) {
      const std::string full = st.sweep ? m.label + "/" + c.name : c.name;
      if (!selected(f.curves, full)) continue;
      std::string legend = st.sweep ? member_legend(m.label) : c.name;
      if (st.sweep && curve_names.size() > 1) legend += "/" + c.name;
      try {
        series.push_back(series_of(c, f, legend, false));
        series.back().points = selected(f.points, full);
        used = true;
      } catch (const Error& e) {
        problems.push_back(e.what());
      }
    }
    members_used += used;
  }
  std::string reference_note;
  if (!f.reference_csv.empty()) {
    const fs::path ref = find_reference(f.reference_csv, ctx.reference_dirs);
    if (ref.empty()) {
      reference_note = fmt::format("The reference curve file {} was not found (looked beside the run and the pipeline file).",
                                   f.reference_csv);
    } else {
      const auto refs = read_curve_file(ref);
      size_t n = 0;
      for (const auto& c : refs) n += selected(f.reference_curves, c.name);
      for (const auto& c : refs) {
        if (!selected(f.reference_curves, c.name)) continue;
        try {
          series.push_back(series_of(c, f, n > 1 ? f.reference_label + ": " + c.name : f.reference_label, true));
        } catch (const Error& e) {
          problems.push_back(e.what());
        }
      }
      reference_note = fmt::format("Dashed black: {} ({}).", f.reference_label, ref.filename().string());
    }
  }
  series.erase(std::remove_if(series.begin(), series.end(), [](const Series& s) { return s.x.empty(); }), series.end());
  const size_t our_series = size_t(std::count_if(series.begin(), series.end(), [](const Series& s) { return !s.reference; }));

  // Thin for drawing only, against the range of everything on the plot (log axes: in decades).
  auto axis = [](double v, bool log) { return log ? std::log10(v) : v; };
  double x_lo = HUGE_VAL, x_hi = -HUGE_VAL, y_lo = HUGE_VAL, y_hi = -HUGE_VAL;
  size_t total = 0, kept = 0;
  for (const auto& s : series)
    for (size_t k = 0; k < s.x.size(); ++k) {
      x_lo = std::min(x_lo, axis(s.x[k], f.log_x)), x_hi = std::max(x_hi, axis(s.x[k], f.log_x));
      y_lo = std::min(y_lo, axis(s.y[k], f.log_y)), y_hi = std::max(y_hi, axis(s.y[k], f.log_y));
    }
  std::string data;
  for (auto& s : series) {
    std::vector<double> ax(s.x.size()), ay(s.y.size());
    for (size_t k = 0; k < s.x.size(); ++k) ax[k] = axis(s.x[k], f.log_x), ay[k] = axis(s.y[k], f.log_y);
    // Lines: fine enough to look smooth; markers: few enough to be seen one by one.
    const auto keep = thin_for_plot(ax, ay, x_hi - x_lo, y_hi - y_lo, s.points ? 1.0 / 60 : 1.0 / 1500);
    data += fmt::format("# {}\n", s.legend);
    for (size_t k : keep) data += fmt::format("{:.9g} {:.9g}\n", s.x[k], s.y[k]);
    data += "\n\n";
    total += s.x.size(), kept += keep.size(), s.kept = keep.size();
  }

  const std::string caption_title = fmt::format("<b>{}.</b> ", esc(f.title));
  std::string ours = fmt::format("Ours: {} against {}, {} curve{}", esc(f.y_label.empty() ? column_label(f.y) : f.y_label),
                                 esc(f.x_label.empty() ? column_label(f.x) : f.x_label), our_series, our_series == 1 ? "" : "s");
  if (st.sweep) ours += fmt::format(" from {} sweep member{}", members_used, members_used == 1 ? "" : "s");
  ours += fmt::format(" (curves: {})", esc([&] {
    std::string g;
    for (const auto& x : f.curves) g += (g.empty() ? "" : ", ") + x;
    return g;
  }()));
  if (f.y == "compliance" || f.x == "compliance") ours += "; compliance = axial strain / applied stress, only where the stress is positive";
  if (f.x_scale != 1 || f.y_scale != 1) ours += fmt::format("; values scaled by {} (x) and {} (y)", f.x_scale, f.y_scale);
  ours += fmt::format(". Drawn with {} of {} points (thinned for drawing only; every metric uses all points).", kept, total);
  std::string caption = caption_title;
  if (!f.paper.empty()) caption += "Paper: " + esc(f.paper) + ". ";
  caption += ours;
  if (!reference_note.empty()) caption += " " + esc(reference_note);
  if (!f.caption.empty()) caption += " " + esc(f.caption);
  const std::string links = fmt::format(
      "<a href=\"figures/{0}.svg\">SVG</a> · <a href=\"figures/{0}.dat\">data</a> · <a href=\"figures/{0}.gp\">gnuplot script</a>",
      esc(stem));

  for (const auto& p : problems) html += "<p class=\"note\">Cannot plot a curve: " + esc(p) + "</p>\n";
  if (series.empty()) {
    std::string have;
    for (const auto& m : st.members)
      for (const auto& c : m.curves) have += (have.empty() ? "" : ", ") + (st.sweep ? m.label + "/" + c.name : c.name);
    html += fmt::format("<p class=\"note\">Nothing to draw: no curve matches the figure's selection (curves available: {}).</p>\n",
                        esc(have.empty() ? "none" : have));
    return html + "<figcaption>" + caption + "</figcaption>\n</figure>\n";
  }

  write_text_atomic((ctx.figures_dir / (stem + ".dat")).string(), data);
  write_text_atomic((ctx.figures_dir / (stem + ".gp")).string(), gnuplot_script(f, st, stem, series));
  if (ctx.gnuplot.empty()) {
    html += fmt::format("<p class=\"note\">gnuplot was not found, so this figure is not drawn. Install it (Debian: "
                        "<code>apt-get install gnuplot-nox</code>) and run <code>creepdem report</code> again, or draw it "
                        "now with <code>gnuplot {}.gp</code> in <code>report/figures/</code>.</p>\n",
                        esc(stem));
    return html + "<figcaption>" + caption + "<br>" + links + "</figcaption>\n</figure>\n";
  }
  AtomicPath png((ctx.figures_dir / (stem + ".png")).string());
  AtomicPath svg((ctx.figures_dir / (stem + ".svg")).string());
  const fs::path log = ctx.figures_dir / (stem + ".log");
  const int rc = run_program(ctx.gnuplot, {"-e", fmt::format("png_out={}; svg_out={}", gq(png.tmp()), gq(svg.tmp())), stem + ".gp"},
                             ctx.figures_dir, log);
  std::error_code ec;
  const bool drawn = rc == 0 && fs::file_size(png.tmp(), ec) > 0 && !ec;
  if (!drawn) {
    html += fmt::format("<p class=\"note\">gnuplot ({}) failed (exit status {}): <code>{}</code></p>\n", esc(ctx.gnuplot), rc,
                        esc(read_text(log, 2000)));
    return html + "<figcaption>" + caption + "<br>" + links + "</figcaption>\n</figure>\n";
  }
  png.commit();
  svg.commit();
  fs::remove(log, ec);
  html += fmt::format("<a href=\"figures/{0}.svg\"><img src=\"figures/{0}.png\" alt=\"{1}\" width=\"960\" height=\"600\"></a>\n",
                      esc(stem), esc(f.title));
  return html + "<figcaption>" + caption + "<br>" + links + "</figcaption>\n</figure>\n";
}

}  // namespace creepdem::report
