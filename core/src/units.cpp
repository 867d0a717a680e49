#include <creepdem/errors.hpp>
#include <creepdem/units.hpp>
#include <fmt/format.h>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>

namespace creepdem {

namespace {
const std::map<std::string, Unit>& table() {
  static const std::map<std::string, Unit> t = {
      {"1", {{0, 0, 0}, 1}},        {"%", {{0, 0, 0}, 0.01}},     {"m", {{1, 0, 0}, 1}},
      {"mm", {{1, 0, 0}, 1e-3}},    {"cm", {{1, 0, 0}, 1e-2}},    {"um", {{1, 0, 0}, 1e-6}},
      {"kg", {{0, 1, 0}, 1}},       {"g", {{0, 1, 0}, 1e-3}},     {"s", {{0, 0, 1}, 1}},
      {"ms", {{0, 0, 1}, 1e-3}},    {"min", {{0, 0, 1}, 60}},     {"h", {{0, 0, 1}, 3600}},
      {"N", {{1, 1, -2}, 1}},       {"kN", {{1, 1, -2}, 1e3}},    {"Pa", {{-1, 1, -2}, 1}},
      {"kPa", {{-1, 1, -2}, 1e3}},  {"MPa", {{-1, 1, -2}, 1e6}},  {"GPa", {{-1, 1, -2}, 1e9}},
      {"J", {{2, 1, -2}, 1}},       {"C", {{0, 0, 0}, 1}},        {"degC", {{0, 0, 0}, 1}},
  };
  return t;
}

// One factor like "MPa", "m^3", "s^-1".
Unit parse_factor(const std::string& f, const std::string& whole) {
  std::string base = f;
  int power = 1;
  if (auto caret = f.find('^'); caret != std::string::npos) {
    base = f.substr(0, caret);
    char* end = nullptr;
    const std::string p = f.substr(caret + 1);
    const long v = std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end) throw Error(fmt::format("unit '{}': bad exponent in '{}'", whole, f));
    // Physical units never need more; a bound also keeps the dimension sums far from int overflow.
    if (v < -12 || v > 12)
      throw Error(fmt::format("unit '{}': exponent {} in '{}' is outside [-12, 12]", whole, p, f));
    power = int(v);
  }
  auto it = table().find(base);
  if (it == table().end()) throw Error(fmt::format("unit '{}': unknown unit '{}'", whole, base));
  Unit u;
  for (int d = 0; d < 3; ++d) u.dim[d] = it->second.dim[d] * power;
  u.to_si = std::pow(it->second.to_si, power);
  return u;
}
}  // namespace

Unit parse_unit(const std::string& text) {
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  if (s.empty()) return Unit{};
  Unit total;
  bool divide = false;
  size_t start = 0;
  for (size_t k = 0; k <= s.size(); ++k) {
    if (k == s.size() || s[k] == '*' || s[k] == '/') {
      const std::string f = s.substr(start, k - start);
      if (f.empty()) throw Error(fmt::format("unit '{}': empty factor", text));
      Unit u = parse_factor(f, text);
      for (int d = 0; d < 3; ++d) total.dim[d] += divide ? -u.dim[d] : u.dim[d];
      total.to_si *= divide ? 1.0 / u.to_si : u.to_si;
      if (k < s.size()) divide = s[k] == '/' ? true : divide;  // everything after '/' divides (a/b*c = a/(b c))
      start = k + 1;
    }
  }
  return total;
}

std::optional<double> parse_quantity(const std::string& text, const std::string& target_unit) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double value = std::strtod(begin, &end);
  if (end == begin) return std::nullopt;
  std::string rest(end);
  while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.front()))) rest.erase(rest.begin());
  while (!rest.empty() && std::isspace(static_cast<unsigned char>(rest.back()))) rest.pop_back();
  if (rest.empty()) return value;
  const Unit given = parse_unit(rest);
  const Unit want = parse_unit(target_unit);
  if (given.dim != want.dim)
    throw Error(fmt::format("'{}' has unit '{}', which cannot be converted to '{}'", text, rest, target_unit));
  return value * given.to_si / want.to_si;
}

}  // namespace creepdem
