// The page bodies: one per study, the index, and their trend verdicts.
#pragma once
#include <string>
#include <vector>

#include "figures.hpp"
#include "report_spec.hpp"
#include "run_data.hpp"
#include "trends.hpp"

namespace creepdem::report {

struct StudyPage {
  const Study* study = nullptr;
  ReportSpec spec;
  std::string title;
  std::vector<TrendResult> trends;
  size_t figures = 0;
  std::string body;  // the HTML inside <main>
};

// Parses the study's report section, evaluates its trends, draws its figures and builds its page body.
StudyPage build_study_page(const Study& st, const FigureContext& ctx);

// The index body: the studies, every trend verdict, the run's provenance.
std::string index_body(const Run& run, const ReportSpec& top, const std::vector<StudyPage>& pages, const std::string& generated_at,
                       bool pdf_made);

}  // namespace creepdem::report
