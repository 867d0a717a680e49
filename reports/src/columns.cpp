#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <cmath>

#include "columns.hpp"

namespace creepdem::report {

std::vector<double> column_values(const Curve& c, const std::string& column) {
  if (column == "time_min" || column == "time_h") {
    std::vector<double> v = c.at("time_s");
    for (auto& x : v) x /= column == "time_h" ? 3600.0 : 60.0;
    return v;
  }
  if (column == "compliance") {
    const auto& eps = c.at("strain");
    const auto& sig = c.at("stress_mpa");
    std::vector<double> v(eps.size(), NAN);
    for (size_t k = 0; k < v.size(); ++k)
      if (sig[k] > 0) v[k] = eps[k] / sig[k];
    return v;
  }
  const auto it = c.columns.find(column);
  if (it == c.columns.end()) {
    std::string have = "time_min, time_h, compliance";
    for (const auto& [name, values] : c.columns) have += ", " + name;
    throw Error(fmt::format("curve '{}' has no column '{}'; available: {}", c.name, column, have));
  }
  return it->second;
}

std::string column_label(const std::string& column) {
  if (column == "time_s") return "time (s)";
  if (column == "time_min") return "time (min)";
  if (column == "time_h") return "time (h)";
  if (column == "stress_mpa") return "axial stress (MPa)";
  if (column == "temperature_c") return "temperature (°C)";
  if (column == "strain") return "axial strain (–)";
  if (column == "compliance") return "creep compliance (1/MPa)";
  return column;
}

}  // namespace creepdem::report
