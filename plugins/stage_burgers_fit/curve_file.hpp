// Reads creep curves in the project's curve format (see core/include/creepdem/curves.hpp, which plugins
// cannot call across the ABI):  curve,time_s,stress_mpa,temperature_c,strain[,extra columns...]
// A small duplicate of the core reader, with the same rejections, each naming the file and line:
// missing columns, wrong field counts, non-numbers, NaN/infinity, times not strictly increasing in a curve.
#pragma once

#include <string>
#include <vector>

#include "csv_io.hpp"

namespace creepdem::data {

struct CurveData {
  std::string name;
  std::vector<double> time_s, stress_mpa, temperature_c, strain;
  std::vector<int> lines;  // source line of each sample, for messages
};

inline std::vector<CurveData> read_curve_file(const std::filesystem::path& path) {
  const CsvTable t = read_csv(path);
  const size_t cn = t.column("curve"), ct = t.column("time_s"), cs = t.column("stress_mpa"),
               cT = t.column("temperature_c"), ce = t.column("strain");
  if (t.rows.empty()) throw CsvError(t.file + ": no data rows after the header");
  std::vector<CurveData> curves;  // in order of first appearance; rows of a curve need not be contiguous
  for (const auto& r : t.rows) {
    const std::string& name = r.fields[cn];
    if (name.empty()) throw CsvError(t.where(r) + ": empty curve name");
    CurveData* c = nullptr;
    for (auto& x : curves)
      if (x.name == name) c = &x;
    if (!c) curves.push_back({name, {}, {}, {}, {}, {}}), c = &curves.back();
    const double time = t.number(r, ct);
    if (!c->time_s.empty() && !(time > c->time_s.back()))
      throw CsvError(t.where(r) + ": time " + r.fields[ct] + " s is not after the previous sample of curve '" + name +
                     "' (line " + std::to_string(c->lines.back()) + ")");
    c->time_s.push_back(time);
    c->stress_mpa.push_back(t.number(r, cs));
    c->temperature_c.push_back(t.number(r, cT));
    c->strain.push_back(t.number(r, ce));
    c->lines.push_back(r.line);
  }
  return curves;
}

}  // namespace creepdem::data
