#include "tests/support/test_env.hpp"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace swatchd::test {

std::optional<std::string> shared_dir() {
  const char* dir = std::getenv("SWATCHD_SHARED_DIR");
  if (!dir || !*dir || !std::filesystem::is_directory(dir)) return std::nullopt;
  return std::string(dir);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace swatchd::test
