// Small CSV reading and atomic writing for the data stages (burgers_fit, micro_parameters).
//
// Why here and not core/include/creepdem/curves.hpp: plugins talk to the engine only through the C ABI and
// cannot link the core library, so the few lines a stage needs to read a dataset live on this side of the
// boundary. Deliberately minimal: comma-separated, no quoting, header line first, blank lines ignored.
// Every error names the file and the 1-based line.
#pragma once

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace creepdem::data {

struct CsvError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CsvRow {
  int line = 0;  // 1-based line in the file
  std::vector<std::string> fields;
};

struct CsvTable {
  std::string file;  // as opened, for messages
  std::vector<std::string> header;
  std::vector<CsvRow> rows;

  // Index of a header column; throws naming the file and the missing column.
  size_t column(const std::string& name) const {
    for (size_t k = 0; k < header.size(); ++k)
      if (header[k] == name) return k;
    throw CsvError(file + ":1: no column '" + name + "' in the header");
  }
  std::string where(const CsvRow& r) const { return file + ":" + std::to_string(r.line); }

  // A finite number from a field; throws "file:line: column 'x': 'abc' is not a number".
  double number(const CsvRow& r, size_t col) const {
    const std::string& s = r.fields[col];
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    const bool whole = !s.empty() && end && *end == '\0';
    if (!whole || errno == ERANGE) throw CsvError(where(r) + ": column '" + header[col] + "': '" + s + "' is not a number");
    if (!std::isfinite(v)) throw CsvError(where(r) + ": column '" + header[col] + "': '" + s + "' is not finite");
    return v;
  }
};

inline std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char ch : line) {
    if (ch == ',') out.push_back(cur), cur.clear();
    else if (ch != '\r') cur += ch;
  }
  out.push_back(cur);
  for (auto& f : out) {  // trim spaces so "1.0, 2.0" reads like "1.0,2.0"
    const auto a = f.find_first_not_of(" \t"), b = f.find_last_not_of(" \t");
    f = a == std::string::npos ? std::string() : f.substr(a, b - a + 1);
  }
  return out;
}

// Reads a whole table; every row must have as many fields as the header.
inline CsvTable read_csv(const std::filesystem::path& path) {
  CsvTable t;
  t.file = path.string();
  std::ifstream in(path);
  if (!in) {
    std::error_code ec;
    const auto abs = std::filesystem::absolute(path, ec);
    throw CsvError(t.file + ": cannot open (looked for " + (ec ? t.file : abs.string()) + ")");
  }
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fields = split_fields(line);
    if (t.header.empty()) {
      t.header = std::move(fields);
      continue;
    }
    if (fields.size() != t.header.size())
      throw CsvError(t.file + ":" + std::to_string(n) + ": " + std::to_string(fields.size()) + " fields, the header has " +
                     std::to_string(t.header.size()));
    t.rows.push_back({n, std::move(fields)});
  }
  if (t.header.empty()) throw CsvError(t.file + ":1: empty file (no header line)");
  return t;
}

// A relative `file` is taken relative to `base` when base is not empty, else to the working directory.
inline std::filesystem::path resolve(const std::string& file, const std::string& base) {
  std::filesystem::path p(file);
  if (p.is_relative() && !base.empty()) p = std::filesystem::path(base) / p;
  return p;
}

// Writes `text` to `path` via a temporary in the same folder and a rename, so nobody sees half a file.
inline void write_text_atomic(const std::filesystem::path& path, const std::string& text) {
  const auto tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw CsvError(path.string() + ": cannot write (temporary " + tmp + ")");
    out << text;
    out.flush();
    if (!out) throw CsvError(path.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw CsvError(path.string() + ": cannot rename the temporary into place");
  }
}

// %.*g with enough digits to round-trip a double when digits = 17; CSV cells for reports use fewer.
inline std::string fmt_num(double v, int digits = 10) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

}  // namespace creepdem::data
