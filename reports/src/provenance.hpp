// The provenance block of a study and of the whole run: commit, seeds, plugins and versions, resolved
// pipeline, wall time, machine.
#pragma once
#include <string>

#include "run_data.hpp"

namespace creepdem::report {

std::string study_provenance(const Study& st);
std::string run_provenance(const Run& run, const std::string& generated_at);

// "1234.5 s (20 min 35 s)".
std::string wall_text(double s);

}  // namespace creepdem::report
