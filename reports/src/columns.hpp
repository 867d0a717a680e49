// The quantities a figure or a curve metric can use: the columns of curves.csv and a few derived ones.
#pragma once
#include <string>
#include <vector>

#include "run_data.hpp"

namespace creepdem::report {

// Values of `column` for each row of `c`: any column of the file, plus time_min, time_h and compliance
// (strain / stress_mpa in 1/MPa, NaN where the stress is not positive: before loading and in recovery).
// Throws creepdem::Error listing the columns available when `column` is none of them.
std::vector<double> column_values(const Curve& c, const std::string& column);

// An axis label with the unit, e.g. "time (h)", "creep compliance (1/MPa)"; the name itself when unknown.
std::string column_label(const std::string& column);

}  // namespace creepdem::report
