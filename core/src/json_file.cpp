// Reading a JSON file (json_file.hpp).
#include <creepdem/errors.hpp>
#include <creepdem/json_file.hpp>
#include <fmt/format.h>

#include <fstream>

namespace creepdem {

nlohmann::json read_json_file(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw Error(fmt::format("{}: cannot be read (missing?)", file.string()));
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(fmt::format("{}: malformed JSON: {}", file.string(), e.what()));
  }
}

}  // namespace creepdem
