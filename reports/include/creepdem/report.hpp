// The automated report: HTML pages with gnuplot figures, our numbers beside the paper's, trend verdicts and
// the run's provenance, generated from a run folder (see reports/README.md for the `report:` section).
#pragma once
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>

namespace creepdem {

// Reads the run folder written by the runner (a single run, a sweep, or a pipeline of pipelines) and writes
// run_dir/report/: index.html, one page per study, full.html (everything on one page, for printing),
// style.css and figures/ (data, gnuplot script, PNG and SVG per figure). Every file is written atomically.
// Throws creepdem::Error naming the file for bad input: no summary.json / sweep_summary.json, malformed JSON
// or YAML, a missing curves.csv, a malformed `report:` section. A missing gnuplot is not an error: the pages
// say so and keep the data and scripts to draw the figures later.
// Environment: CREEPDEM_GNUPLOT / CREEPDEM_WEASYPRINT name the programs (default: found on PATH; set to
// an empty string or "none" to skip them).
void write_report(const std::filesystem::path& run_dir);

// Checks a pipeline's `report:` section (keys, types, `expect` values) without any results, so a typo is
// reported before a long run rather than after it. `where` names the file for the error message.
void check_report_section(const YAML::Node& report, const std::string& where);

// The same for a pipeline file and, for a pipeline of pipelines, every file in its `studies:` (relative to it).
// Reads only the YAML (no plugins needed). Throws creepdem::Error naming the file.
void check_report_sections(const std::filesystem::path& pipeline_file);

}  // namespace creepdem
