// A sieve analysis ("size:passing" pairs) as the gradation stage reads it, and the passing fraction at any
// size in between. Header-only, no engine types: the gradation stage, the gradation check and the tests use it.
//
// Text format: "2.36:100,1.18:78.1,0.6:49.1" = sieve opening in MILLIMETRES : percent passing by mass.
// This is the one place creepdem accepts mm instead of SI, because gradation tables are always printed that
// way (Table 1 of the paper); everything parsed here is converted to metres and fractions at once.
//
// Between two sieves the passing fraction is interpolated linearly in log(size): the mass is spread
// uniformly in log d within each band, the usual assumption when a table has no sieve in between.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <vector>

namespace creepdem::specimen {

namespace detail {
// "%g"-style text of a number (std::to_string prints six fixed decimals).
inline std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}
inline double parse_number(const std::string& word, const std::string& entry, size_t n, const char* what) {
  const std::string w = trim(word);
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(w.c_str(), &end);
  if (w.empty() || end != w.c_str() + w.size() || errno == ERANGE || !std::isfinite(v))
    throw std::invalid_argument("entry " + std::to_string(n) + " ('" + entry + "'): " + what + " '" + w +
                                "' is not a number");
  return v;
}
}  // namespace detail

struct Sieve {
  double size_m;   // opening, m
  double passing;  // mass fraction passing, 0..1
};

// Sieves sorted by increasing size.
struct SieveTable {
  std::vector<Sieve> sieves;

  double smallest() const { return sieves.front().size_m; }
  double largest() const { return sieves.back().size_m; }

  // Mass fraction passing a sieve of opening d (log-linear between sieves). d must lie within the table.
  double passing(double d) const {
    if (d < smallest() * (1 - 1e-12) || d > largest() * (1 + 1e-12))
      throw std::invalid_argument("sieve size " + detail::g(d * 1e3) + " mm is outside the gradation table (" +
                                  detail::g(smallest() * 1e3) + " to " + detail::g(largest() * 1e3) + " mm)");
    for (size_t k = 0; k + 1 < sieves.size(); ++k) {
      const Sieve &a = sieves[k], &b = sieves[k + 1];
      if (d <= b.size_m) {
        const double t = std::log(std::max(d, a.size_m) / a.size_m) / std::log(b.size_m / a.size_m);
        return a.passing + t * (b.passing - a.passing);
      }
    }
    return sieves.back().passing;
  }
};


// Parses "size_mm:percent,..." (entries in any order). Throws std::invalid_argument with a message that names
// the offending entry: not "size:percent", not numbers, size <= 0, percent outside 0..100, a size given
// twice, a passing percentage that falls as the size grows (equal values are a gap in the grading and are
// allowed), or a largest sieve that does not pass 100% (material above it would have no size).
inline SieveTable parse_sieve_table(const std::string& text) {
  const std::string format = "expected 'size_mm:passing_percent,...', e.g. '2.36:100,1.18:78.1,0.6:49.1'";
  SieveTable t;
  if (detail::trim(text).empty()) throw std::invalid_argument("the sieve table is empty; " + format);
  size_t start = 0, n = 0;
  while (start <= text.size()) {
    size_t comma = text.find(',', start);
    if (comma == std::string::npos) comma = text.size();
    const std::string entry = detail::trim(text.substr(start, comma - start));
    ++n;
    if (entry.empty())
      throw std::invalid_argument("entry " + std::to_string(n) + " is empty (a stray comma?); " + format);
    const auto colon = entry.find(':');
    if (colon == std::string::npos || entry.find(':', colon + 1) != std::string::npos)
      throw std::invalid_argument("entry " + std::to_string(n) + " ('" + entry + "') is not 'size_mm:passing_percent'; " +
                                  format);
    const double size_mm = detail::parse_number(entry.substr(0, colon), entry, n, "size");
    const double percent = detail::parse_number(entry.substr(colon + 1), entry, n, "passing percentage");
    if (!(size_mm > 0))
      throw std::invalid_argument("entry " + std::to_string(n) + " ('" + entry + "'): the sieve size must be > 0 mm");
    if (percent < 0 || percent > 100)
      throw std::invalid_argument("entry " + std::to_string(n) + " ('" + entry +
                                  "'): the passing percentage must be within 0..100");
    t.sieves.push_back({size_mm * 1e-3, percent / 100.0});
    start = comma + 1;
  }
  std::sort(t.sieves.begin(), t.sieves.end(), [](const Sieve& a, const Sieve& b) { return a.size_m < b.size_m; });
  for (size_t k = 0; k + 1 < t.sieves.size(); ++k) {
    const Sieve &a = t.sieves[k], &b = t.sieves[k + 1];
    const std::string sa = detail::g(a.size_m * 1e3), sb = detail::g(b.size_m * 1e3);
    if (a.size_m == b.size_m)
      throw std::invalid_argument("the sieve " + sa + " mm is given twice");
    if (b.passing < a.passing)
      throw std::invalid_argument("passing percentages must increase with sieve size, but the " + sb + " mm sieve passes " +
                                  detail::g(b.passing * 100) + "% and the smaller " + sa + " mm sieve passes " +
                                  detail::g(a.passing * 100) + "%");
  }
  if (t.sieves.back().passing < 1.0)
    throw std::invalid_argument("the largest sieve (" + detail::g(t.largest() * 1e3) + " mm) passes only " +
                                detail::g(t.sieves.back().passing * 100) +
                                "%: the material retained on it has no size; add a larger sieve that passes 100%");
  return t;
}

}  // namespace creepdem::specimen
