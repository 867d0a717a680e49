// Quantities with units at the edges: pipeline files may write "0.6 MPa", "1 mm", "3 h", "40 %"; the reader
// converts them once into the SI unit a parameter declares. Plain numbers are taken as SI already.
#pragma once
#include <array>
#include <optional>
#include <string>

namespace creepdem {

// Dimension exponents (m, kg, s) and the factor to SI. Temperature is not converted (deg C stays deg C).
struct Unit {
  std::array<int, 3> dim{0, 0, 0};
  double to_si = 1.0;
};

// Parses a unit expression such as "MPa", "N/m", "N*s/m", "MPa*s", "kg/m^3", "1/s", "1", "%". Throws Error.
Unit parse_unit(const std::string& text);

// Parses "<number> [unit]" and converts to `target_unit` (a schema unit string). Throws Error with a message
// that names the expected unit when the dimensions do not match. Returns nullopt if `text` is not a number.
std::optional<double> parse_quantity(const std::string& text, const std::string& target_unit);

}  // namespace creepdem
