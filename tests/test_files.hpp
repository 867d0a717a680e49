// Small file helpers shared by the tests that read what a run wrote.
#pragma once
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace test_files {

// The whole file (empty when it cannot be read: the assertion on its content then fails and says so).
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace test_files
