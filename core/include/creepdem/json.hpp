// A small JSON writer (we only write JSON; nothing here parses it).
#pragma once
#include <cmath>
#include <fmt/format.h>
#include <string>

namespace creepdem::json {

inline std::string escape(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      case '\t': o += "\\t"; break;
      case '\r': o += "\\r"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) o += fmt::format("\\u{:04x}", int(c));
        else o += c;
    }
  }
  return o + "\"";
}

// Numbers round-trip exactly ({:.17g}); non-finite values become null (JSON has no NaN).
inline std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  return fmt::format("{:.17g}", v);
}

}  // namespace creepdem::json
