// One figure of a study: its data and gnuplot script in report/figures/, drawn to PNG and SVG by gnuplot.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "report_spec.hpp"
#include "run_data.hpp"

namespace creepdem::report {

struct FigureContext {
  std::filesystem::path figures_dir;   // report/figures
  std::string gnuplot;                 // "" when not available
  std::vector<std::filesystem::path> reference_dirs;  // where a figure's reference csv is looked for
};

// Writes <stem>.dat and <stem>.gp, runs gnuplot (PNG and SVG, each written atomically) and returns the HTML
// <figure> (image, caption saying what the paper's figure is and what we plotted, links to SVG, data, script).
// Problems that are not bad input (gnuplot missing or failing, no matching curve) are said on the page.
std::string render_figure(const FigureSpec& f, const Study& st, const std::string& stem, const FigureContext& ctx);

// Indices of the points to keep for drawing: the first and the last, and every point that moves more than
// `eps` of the plotted range (rx, ry) in x or y from the last one kept. Metrics never use thinned data.
std::vector<size_t> thin_for_plot(const std::vector<double>& x, const std::vector<double>& y, double rx, double ry,
                                  double eps);

}  // namespace creepdem::report
