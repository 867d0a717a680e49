// "key=value, key=value" lists (SI numbers) for stage parameters that pass extra values to a contact plugin,
// e.g. mortar_mortar_params: "friction=0.3, k_ks=2e5". Pure text handling, no engine types.
#pragma once

#include <cctype>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace creepdem::kv {

using List = std::vector<std::pair<std::string, double>>;

inline std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

// Throws std::invalid_argument naming `what` and the bad item.
inline List parse(const std::string& text, const std::string& what) {
  List out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find_first_of(",;", start);
    if (end == std::string::npos) end = text.size();
    const std::string item = trim(text.substr(start, end - start));
    start = end + 1;
    if (item.empty()) continue;
    const size_t eq = item.find('=');
    if (eq == std::string::npos) throw std::invalid_argument(what + ": '" + item + "' is not key=value");
    const std::string key = trim(item.substr(0, eq)), value = trim(item.substr(eq + 1));
    char* stop = nullptr;
    const double v = std::strtod(value.c_str(), &stop);
    if (key.empty() || value.empty() || *stop)
      throw std::invalid_argument(what + ": '" + item + "' needs a key and a plain SI number");
    out.emplace_back(key, v);
  }
  return out;
}

// Sets key to v (replacing an earlier value).
inline void set(List& l, const std::string& key, double v) {
  for (auto& [k, x] : l)
    if (k == key) return void(x = v);
  l.emplace_back(key, v);
}

// "a, b; c" -> {"a", "b", "c"} (empty items dropped).
inline std::vector<std::string> parse_names(const std::string& text) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find_first_of(",;", start);
    if (end == std::string::npos) end = text.size();
    const std::string item = trim(text.substr(start, end - start));
    if (!item.empty()) out.push_back(item);
    start = end + 1;
  }
  return out;
}

inline void merge(List& into, const List& over) {
  for (const auto& [k, v] : over) set(into, k, v);
}

}  // namespace creepdem::kv
