// Finding and running the external drawing programs (gnuplot, weasyprint).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace creepdem::report {

// The program to use: $env_var when set ("" or "none": none), else `name` found on PATH; "" when absent.
std::string find_program(const char* env_var, const char* name);

// Runs `program args...` in `cwd` with stdout and stderr into `log_file`; returns the exit status
// (127 when it could not be started, 128 + signal when killed).
int run_program(const std::string& program, const std::vector<std::string>& args, const std::filesystem::path& cwd,
                const std::filesystem::path& log_file);

}  // namespace creepdem::report
