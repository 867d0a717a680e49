// Creep curves in the project's curve format, the one format every creep curve is written and read in:
//   curve,time_s,stress_mpa,temperature_c,strain[,extra columns...]
// header line first; one row per sample; compressive axial strain positive; stress_mpa is the applied stress
// at that time (a row with 0 after loading is recovery). Extra columns (e.g. compliance_per_mpa) are kept.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace creepdem {

struct Curve {
  std::string name;
  std::vector<double> time_s, stress_mpa, temperature_c, strain;
  std::map<std::string, std::vector<double>> extra;  // extra columns by header name
  std::vector<size_t> line;  // file line of each row, set by read_curves (empty for curves built in memory)
  size_t size() const { return time_s.size(); }
};

// Reads a curve file. Throws creepdem::Error naming the file and line for: a missing or unreadable file, a
// header without the five required columns, a row with the wrong number of fields, text where a number
// belongs, NaN or infinity, times not strictly increasing within a curve, an empty file.
// Curves are returned in order of first appearance; rows of a curve need not be contiguous.
std::vector<Curve> read_curves(const std::filesystem::path& file);

// Writes curves (atomically), with any extra columns that every curve has.
void write_curves(const std::filesystem::path& file, const std::vector<Curve>& curves);

// The curve named `name`, or throws Error listing the names available in `file_label`.
const Curve& find_curve(const std::vector<Curve>& curves, const std::string& name, const std::string& file_label);

}  // namespace creepdem
