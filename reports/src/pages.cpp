#include <fmt/format.h>

#include <cmath>

#include "html.hpp"
#include "pages.hpp"
#include "provenance.hpp"
#include "tables.hpp"

namespace creepdem::report {

namespace {

std::string kind_text(const Study& st) {
  if (!st.sweep) return "single run";
  std::string axes;
  for (const auto& [k, vs] : st.sweep_axes) axes += (axes.empty() ? "" : " × ") + k;
  return fmt::format("sweep of {} runs{}", st.members.size(), axes.empty() ? "" : " over " + axes);
}

std::string badge(Verdict v) { return fmt::format("<span class=\"verdict {}\">{}</span>", verdict_class(v), verdict_name(v)); }

std::string trend_block(const TrendSpec& t, const TrendResult& r) {
  std::string h = fmt::format("<div class=\"trend {}\">\n<h3>{} {}</h3>\n", verdict_class(r.verdict), badge(r.verdict), esc(t.statement));
  std::string paper = "The paper: " + esc(t.statement) + (t.paper.empty() ? "" : " (" + esc(t.paper) + ")");
  paper += fmt::format("; checked as <code>{}</code> {} over <code>{}</code>", esc(t.metric), expect_name(t.expect),
                       esc(r.over.empty() ? (t.over.empty() ? "?" : t.over) : r.over));
  paper += t.expect == Expect::differs ? fmt::format(", differing by more than {:.2f} %.", 100 * t.tolerance)
                                       : fmt::format(", a change within ±{:.2f} % counting as flat.", 100 * t.tolerance);
  h += "<p>" + paper + "</p>\n";
  if (!r.measured.empty()) h += "<p><b>Ours:</b> " + esc(r.measured) + ".</p>\n";
  h += "<p><b>Verdict:</b> " + esc(verdict_name(r.verdict)) + " — " + esc(r.reason) + ".</p>\n";
  if (!r.points.empty() && r.over != "member") {
    h += fmt::format("<table>\n<tr><th>{}</th><th>runs</th><th>{} (mean)</th><th>min</th><th>max</th></tr>\n", esc(r.over), esc(t.metric));
    for (const auto& p : r.points)
      h += fmt::format("<tr><td>{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td><td class=\"num\">{}</td></tr>\n",
                       esc(p.x_text), p.values.size(), num(p.mean), num(p.min), num(p.max));
    h += "</table>\n";
  } else if (!r.points.empty()) {
    h += fmt::format("<table>\n<tr><th>run</th><th>{}</th></tr>\n", esc(t.metric.rfind("curve.", 0) == 0 && t.metric.find('.', 6) == std::string::npos
                                                                         ? t.metric + " (last value)" : t.metric));
    for (const auto& p : r.points) h += fmt::format("<tr><td>{}</td><td class=\"num\">{}</td></tr>\n", esc(p.x_text), num(p.mean));
    h += "</table>\n";
  }
  if (r.verdict == Verdict::disagrees) {
    h += t.why_if_disagree.empty()
             ? "<div class=\"why\"><p><b>Why we disagree:</b> the pipeline gives no explanation (<code>why_if_disagree</code>).</p></div>\n"
             : "<div class=\"why\"><p><b>Why we disagree:</b></p>" + paragraphs(t.why_if_disagree) + "</div>\n";
  } else if (r.verdict == Verdict::agrees && !t.why_if_agree.empty()) {
    h += "<p><b>What in our model produces it:</b></p>" + paragraphs(t.why_if_agree);
  }
  return h + "</div>\n";
}

}  // namespace

StudyPage build_study_page(const Study& st, const FigureContext& ctx) {
  StudyPage pg;
  pg.study = &st;
  pg.spec = parse_report_spec(st.resolved["report"], (st.folder / "resolved.yaml").string());
  pg.title = pg.spec.title.empty() ? st.name : pg.spec.title;
  std::string b = fmt::format("<section class=\"study\" id=\"{}\">\n<h1>{}</h1>\n", esc(st.slug), esc(pg.title));
  b += fmt::format("<p class=\"lead\">Study <code>{}</code>: {}{}.</p>\n", esc(st.name), esc(kind_text(st)),
                   pg.spec.paper.empty() ? "" : "; the paper's " + esc(pg.spec.paper));
  b += paragraphs(pg.spec.text);
  if (!pg.spec.given)
    b += "<p class=\"note\">The pipeline has no <code>report:</code> section: this page shows the default figure (strain "
         "against time, every curve) and every result. See reports/README.md.</p>\n";

  if (!pg.spec.trends.empty()) {
    b += "<h2>Trends the paper states</h2>\n";
    for (const auto& t : pg.spec.trends) {
      pg.trends.push_back(evaluate_trend(t, st));
      b += trend_block(t, pg.trends.back());
    }
  }

  std::vector<FigureSpec> figures = pg.spec.figures;
  bool has_curves = false;
  for (const auto& m : st.members) has_curves = has_curves || !m.curves.empty();
  if (figures.empty() && has_curves) {  // the default figure; a study without curves (e.g. a table audit) has none
    FigureSpec f;
    f.id = "strain";
    f.title = "Axial strain against time";
    figures.push_back(f);
  }
  if (!figures.empty()) b += "<h2>Figures</h2>\n";
  for (const auto& f : figures) {
    b += render_figure(f, st, st.slug + "_" + f.id, ctx);
    ++pg.figures;
  }
  b += compare_table(pg.spec, st);
  if (!pg.spec.tables.empty()) {
    b += "<h2>Tables</h2>\n";
    for (const auto& t : pg.spec.tables) b += spec_table(t, st);
  }
  b += "<h2>Results</h2>\n" + all_results_table(st);
  b += study_provenance(st);
  pg.body = b + "</section>\n";
  return pg;
}

std::string index_body(const Run& run, const ReportSpec& top, const std::vector<StudyPage>& pages, const std::string& generated_at,
                       bool pdf_made) {
  std::string b = "<h1>" + esc(top.title.empty() ? run.name : top.title) + "</h1>\n";
  b += fmt::format("<p class=\"lead\">Report of the creepdem run <code>{}</code>: {} stud{}. Every figure is redrawn from this "
                   "run's own results; no result is tuned to match the paper.</p>\n",
                   esc(run.name), pages.size(), pages.size() == 1 ? "y" : "ies");
  b += paragraphs(top.text);
  if (run.of_studies && (!top.figures.empty() || !top.trends.empty() || !top.compare.empty() || !top.tables.empty()))
    b += "<p class=\"note\">The top pipeline's report section has figures, trends, comparisons or tables; those belong in "
         "the studies' own report sections and are not shown here.</p>\n";
  b += "<h2>Studies</h2>\n<table>\n<tr><th>study</th><th>what</th><th>runs</th><th>figures</th><th>trends</th><th>wall time</th></tr>\n";
  for (const auto& pg : pages) {
    size_t counts[3] = {0, 0, 0};
    for (const auto& t : pg.trends) ++counts[int(t.verdict)];
    std::string tr;
    const Verdict order[] = {Verdict::agrees, Verdict::disagrees, Verdict::untested};
    for (Verdict v : order)
      if (counts[int(v)]) tr += (tr.empty() ? "" : " ") + fmt::format("{} {}", counts[int(v)], badge(v));
    b += fmt::format("<tr><td><a href=\"{}.html\">{}</a></td><td>{}</td><td>{}</td><td class=\"num\">{}</td><td>{}</td><td class=\"num\">{}</td></tr>\n",
                     esc(pg.study->slug), esc(pg.study->name), esc(pg.title), esc(kind_text(*pg.study)), pg.figures,
                     tr.empty() ? "—" : tr, esc(wall_text(pg.study->wall_s)));
  }
  b += "</table>\n";
  bool any = false;
  for (const auto& pg : pages) any = any || !pg.trends.empty();
  if (any) {
    b += "<h2>Trends the paper states, and ours</h2>\n<table>\n<tr><th>the paper</th><th>study</th><th>ours</th><th>verdict</th></tr>\n";
    for (const auto& pg : pages)
      for (size_t k = 0; k < pg.trends.size(); ++k) {
        const auto& r = pg.trends[k];
        b += fmt::format("<tr><td>{}</td><td><a href=\"{}.html\">{}</a></td><td>{}</td><td>{}</td></tr>\n", esc(pg.spec.trends[k].statement),
                         esc(pg.study->slug), esc(pg.study->name), esc(r.measured.empty() ? r.reason : r.measured), badge(r.verdict));
      }
    b += "</table>\n";
  }
  b += run_provenance(run, generated_at);
  b += "<p>The whole report on one page: <a href=\"full.html\">full.html</a>";
  if (pdf_made) b += " · as PDF: <a href=\"report.pdf\">report.pdf</a>";
  return b + ".</p>\n";
}

}  // namespace creepdem::report
