// Reading a JSON file (a run's summary.json, a sweep's index) with errors that name the file.
#pragma once
#include <nlohmann/json.hpp>

#include <filesystem>

namespace creepdem {

// Reads a JSON file; throws Error naming the file (and the byte position of a syntax error).
nlohmann::json read_json_file(const std::filesystem::path& file);

}  // namespace creepdem
