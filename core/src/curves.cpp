// Reading and writing the curve format (see curves.hpp). Every error names the file and the line, because
// curve files are written by hand, by spreadsheets and by other programs, and a bare "bad number" is useless.
#include <creepdem/atomic_file.hpp>
#include <creepdem/curves.hpp>
#include <creepdem/errors.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

namespace creepdem {
namespace {

constexpr std::array<const char*, 5> kRequired = {"curve", "time_s", "stress_mpa", "temperature_c", "strain"};

std::string trim(std::string_view s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  std::string out(s.substr(a, b - a));
  // A field quoted by a spreadsheet ("name"): the quotes are not part of it (no embedded commas supported).
  if (out.size() >= 2 && out.front() == '"' && out.back() == '"') out = out.substr(1, out.size() - 2);
  return out;
}

std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> f;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    f.push_back(trim(std::string_view(line).substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos) return f;
    start = comma + 1;
  }
}

bool blank_or_comment(const std::string& line) {
  for (char c : line) {
    if (c == '#') return true;
    if (c != ' ' && c != '\t' && c != '\r') return false;
  }
  return true;
}

struct Where {
  const std::filesystem::path& file;
  size_t line;
  std::string operator()(const std::string& what) const { return fmt::format("{}:{}: {}", file.string(), line, what); }
};

double parse_number(const std::string& text, const std::string& column, const Where& where) {
  if (text.empty()) throw Error(where(fmt::format("column '{}' is empty", column)));
  const char* first = text.data();
  const char* last = text.data() + text.size();
  if (*first == '+') ++first;  // from_chars does not take a leading '+'
  double v = 0;
  const auto [ptr, ec] = std::from_chars(first, last, v);
  if (ec == std::errc::result_out_of_range)
    throw Error(where(fmt::format("column '{}': '{}' is out of the range of a double", column, text)));
  if (ec != std::errc() || ptr != last)
    throw Error(where(fmt::format("column '{}': '{}' is not a number", column, text)));
  if (!std::isfinite(v)) throw Error(where(fmt::format("column '{}': '{}' is not finite (NaN or infinity)", column, text)));
  return v;
}

// A name as a field that reads back as the same name: quoted when, bare, it would be taken for a comment
// ('#' first), lose its edge spaces, or lose a pair of quotes of its own (the reader strips one pair).
std::string name_field(const std::string& name) {
  const auto space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  const bool needs = !name.empty() && (name.front() == '#' || space(name.front()) || space(name.back()) ||
                                       (name.size() >= 2 && name.front() == '"' && name.back() == '"'));
  return needs ? '"' + name + '"' : name;
}

}  // namespace

std::vector<Curve> read_curves(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot open the curve file", file.string()));
  std::string line;
  size_t line_no = 0;

  // Header: the first line that is neither blank nor a comment.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (line_no == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // UTF-8 byte order mark
    if (blank_or_comment(line)) continue;
    header = split_fields(line);
    break;
  }
  if (header.empty()) throw Error(fmt::format("{}: the file is empty (no header line)", file.string()));
  const Where at_header{file, line_no};
  std::set<std::string> seen;
  for (const auto& h : header) {
    if (h.empty()) throw Error(at_header("the header has an empty column name"));
    if (!seen.insert(h).second) throw Error(at_header(fmt::format("the header names column '{}' twice", h)));
  }
  std::array<size_t, 5> col{};
  for (size_t r = 0; r < kRequired.size(); ++r) {
    size_t k = 0;
    while (k < header.size() && header[k] != kRequired[r]) ++k;
    if (k == header.size())
      throw Error(at_header(fmt::format("the header lacks the column '{}' (required: curve,time_s,stress_mpa,"
                                        "temperature_c,strain)",
                                        kRequired[r])));
    col[r] = k;
  }
  std::vector<size_t> extra_cols;
  for (size_t k = 0; k < header.size(); ++k)
    if (std::find(col.begin(), col.end(), k) == col.end()) extra_cols.push_back(k);

  std::vector<Curve> curves;
  std::map<std::string, size_t> index;
  std::map<std::string, size_t> last_line;  // line of each curve's previous row, for the ordering message
  size_t rows = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (blank_or_comment(line)) continue;
    const Where where{file, line_no};
    const auto f = split_fields(line);
    if (f.size() != header.size())
      throw Error(where(fmt::format("{} fields where the header has {}", f.size(), header.size())));
    const std::string& name = f[col[0]];
    if (name.empty()) throw Error(where("the curve name is empty"));
    const double t = parse_number(f[col[1]], kRequired[1], where);
    const double s = parse_number(f[col[2]], kRequired[2], where);
    const double temp = parse_number(f[col[3]], kRequired[3], where);
    const double e = parse_number(f[col[4]], kRequired[4], where);
    auto [it, added] = index.emplace(name, curves.size());
    if (added) {
      curves.emplace_back();
      curves.back().name = name;
      for (size_t k : extra_cols) curves.back().extra[header[k]];
    }
    Curve& c = curves[it->second];
    if (!c.time_s.empty() && !(t > c.time_s.back()))
      throw Error(where(fmt::format("curve '{}': time {} s is {} the time {} s of its row on line {} (times must "
                                    "increase strictly within a curve)",
                                    name, f[col[1]], t == c.time_s.back() ? "a duplicate of" : "before",
                                    c.time_s.back(), last_line[name])));
    c.time_s.push_back(t);
    c.stress_mpa.push_back(s);
    c.temperature_c.push_back(temp);
    c.strain.push_back(e);
    c.line.push_back(line_no);
    for (size_t k : extra_cols) c.extra[header[k]].push_back(parse_number(f[k], header[k], where));
    last_line[name] = line_no;
    ++rows;
  }
  if (in.bad()) throw Error(fmt::format("{}: read error after line {}", file.string(), line_no));
  if (rows == 0) throw Error(fmt::format("{}: the file has a header but no data rows", file.string()));
  return curves;
}

void write_curves(const std::filesystem::path& file, const std::vector<Curve>& curves) {
  // Extra columns that every curve has (and with one value per row): others cannot be written as a table.
  std::vector<std::string> extras;
  if (!curves.empty())
    for (const auto& [key, values] : curves.front().extra) {
      bool everywhere = true;
      for (const auto& c : curves) {
        const auto it = c.extra.find(key);
        everywhere = everywhere && it != c.extra.end() && it->second.size() == c.size();
      }
      if (everywhere) extras.push_back(key);
    }
  std::string s = "curve,time_s,stress_mpa,temperature_c,strain";
  for (const auto& k : extras) s += "," + k;
  s += "\n";
  for (const auto& c : curves) {
    if (c.stress_mpa.size() != c.size() || c.temperature_c.size() != c.size() || c.strain.size() != c.size())
      throw Error(fmt::format("cannot write {}: curve '{}' has columns of different lengths", file.string(), c.name));
    if (c.name.find_first_of(",\n") != std::string::npos)
      throw Error(fmt::format("cannot write {}: curve name '{}' holds a comma or a line break", file.string(), c.name));
    for (size_t i = 0; i < c.size(); ++i) {
      // {} is the shortest text that reads back as the same double.
      s += fmt::format("{},{},{},{},{}", name_field(c.name), c.time_s[i], c.stress_mpa[i], c.temperature_c[i], c.strain[i]);
      for (const auto& k : extras) s += fmt::format(",{}", c.extra.at(k)[i]);
      s += "\n";
    }
  }
  write_text_atomic(file.string(), s);
}

const Curve& find_curve(const std::vector<Curve>& curves, const std::string& name, const std::string& file_label) {
  for (const auto& c : curves)
    if (c.name == name) return c;
  std::string names;
  for (const auto& c : curves) names += (names.empty() ? "" : ", ") + c.name;
  throw Error(fmt::format("{}: no curve named '{}' (curves in it: {})", file_label, name, names));
}

}  // namespace creepdem
