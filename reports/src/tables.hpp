// The study's tables: our numbers beside the paper's, tables the pipeline asks for, every result.
#pragma once
#include <string>

#include "report_spec.hpp"
#include "run_data.hpp"

namespace creepdem::report {

// Quantity | paper | ours | unit | relative difference (ours − paper) / |paper| [| within tolerance].
std::string compare_table(const ReportSpec& spec, const Study& st);

// A `tables:` entry: a CSV file the run wrote, or summary.results columns with one row per member.
std::string spec_table(const TableSpec& t, const Study& st);

// Every summary.results value, one column per member (in a <details> block).
std::string all_results_table(const Study& st);

// The relative difference, e.g. "+12.3 %" (absolute difference when the paper's value is 0).
std::string relative_difference(double ours, double paper);

}  // namespace creepdem::report
