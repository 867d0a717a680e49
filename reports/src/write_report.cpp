// write_report: reads the run, builds every page, draws the figures, writes report/ (each file atomically).
#include <creepdem/atomic_file.hpp>
#include <creepdem/errors.hpp>
#include <creepdem/report.hpp>
#include <creepdem/runner.hpp>
#include <fmt/format.h>

#include <ctime>
#include <set>

#include "html.hpp"
#include "pages.hpp"
#include "process.hpp"
#include "templates.hpp"

namespace creepdem {
namespace fs = std::filesystem;
using namespace report;

namespace {

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[64];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

std::string nav_html(const std::vector<StudyPage>& pages) {
  std::string n = "<a href=\"index.html\">Index</a>";
  for (const auto& pg : pages) n += fmt::format("<a href=\"{}.html\">{}</a>", esc(pg.study->slug), esc(pg.study->name));
  return n + "<a href=\"full.html\">All on one page</a>";
}

std::string footer_html(const std::string& generated_at, bool gnuplot, bool pdf_made) {
  std::string f = fmt::format("Generated {} by <code>creepdem report</code> ({}). ", esc(generated_at), esc(build_commit()));
  f += gnuplot ? "Figures drawn by gnuplot from this run's curves. "
               : "gnuplot was not found: figures are not drawn (Debian: <code>apt-get install gnuplot-nox</code>). ";
  f += pdf_made ? "PDF: <a href=\"report.pdf\">report.pdf</a> (made by weasyprint from full.html)."
                : "PDF: install weasyprint (Debian: <code>apt-get install weasyprint</code>) and run <code>creepdem report RUN_DIR</code> "
                  "again, or run <code>weasyprint full.html report.pdf</code> in this folder, or print full.html from a browser.";
  return f;
}

// Files in report/figures that this report did not write are from an older report: removed.
void remove_stale_figures(const fs::path& dir, const std::set<std::string>& stems) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".png" && ext != ".svg" && ext != ".dat" && ext != ".gp" && ext != ".log") continue;
    if (!stems.count(e.path().stem().string())) fs::remove(e.path(), ec);
  }
}

}  // namespace

void write_report(const fs::path& run_dir) {
  const Run run = read_run(run_dir);
  // Check every report section before drawing anything: a bad one fails fast and names its file.
  const ReportSpec top = parse_report_spec(run.resolved["report"], (run_dir / "resolved.yaml").string());
  for (const auto& st : run.studies) (void)parse_report_spec(st.resolved["report"], (st.folder / "resolved.yaml").string());

  // Absolute: gnuplot and weasyprint run inside report/ and write to temporary names given as paths.
  const fs::path out = fs::absolute(run_dir) / "report";
  FigureContext ctx;
  ctx.figures_dir = out / "figures";
  std::error_code ec;
  fs::create_directories(ctx.figures_dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot be created: {}", ctx.figures_dir.string(), ec.message()));
  ctx.gnuplot = find_program("CREEPDEM_GNUPLOT", "gnuplot");

  const std::string generated = utc_now();
  std::vector<StudyPage> pages;
  std::set<std::string> stems;
  for (const auto& st : run.studies) {
    // A figure's reference curves (e.g. digitised from the paper) are looked for beside the run, then beside
    // the pipeline file (its path as given to `creepdem run`, so also relative to the current folder).
    FigureContext c = ctx;
    c.reference_dirs = {st.folder, run_dir};
    if (st.resolved["source"] && st.resolved["source"].IsScalar()) {
      const fs::path src = st.resolved["source"].Scalar();
      c.reference_dirs.push_back(src.parent_path());
      c.reference_dirs.push_back(run_dir / src.parent_path());
    }
    c.reference_dirs.push_back(fs::current_path(ec));
    pages.push_back(build_study_page(st, c));
    const ReportSpec& spec = pages.back().spec;
    if (spec.figures.empty()) stems.insert(st.slug + "_strain");  // the default figure
    for (const auto& f : spec.figures) stems.insert(st.slug + "_" + f.id);
  }
  remove_stale_figures(ctx.figures_dir, stems);

  write_text_atomic((out / "style.css").string(), style_css());
  const std::string nav = nav_html(pages);
  const std::string title = top.title.empty() ? run.name : top.title;

  // One page with everything (for printing and the PDF), then the PDF, then the pages that link to it.
  std::string all = index_body(run, top, pages, generated, false);
  for (const auto& pg : pages) all += pg.body;
  write_text_atomic((out / "full.html").string(), page(title, nav, all, footer_html(generated, !ctx.gnuplot.empty(), false)));
  bool pdf = false;
  if (const std::string weasy = find_program("CREEPDEM_WEASYPRINT", "weasyprint"); !weasy.empty()) {
    AtomicPath tmp((out / "report.pdf").string());
    const int rc = run_program(weasy, {"full.html", tmp.tmp()}, out, out / "weasyprint.log");
    if (rc == 0 && fs::file_size(tmp.tmp(), ec) > 0 && !ec) {
      tmp.commit();
      pdf = true;
      fs::remove(out / "weasyprint.log", ec);
    }
  }
  if (!pdf) fs::remove(out / "report.pdf", ec);  // an older PDF would not match these pages
  const std::string footer = footer_html(generated, !ctx.gnuplot.empty(), pdf);
  for (const auto& pg : pages)
    write_text_atomic((out / (pg.study->slug + ".html")).string(), page(pg.title, nav, pg.body, footer));
  write_text_atomic((out / "index.html").string(), page(title, nav, index_body(run, top, pages, generated, pdf), footer));
}

}  // namespace creepdem
