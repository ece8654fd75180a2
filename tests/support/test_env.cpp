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

api::Upload sample_asset_upload(const std::string& file) {
  namespace fs = std::filesystem;
  const fs::path path(file);
  api::Upload up;
  up.document = read_file(file);
  up.kind = path.extension() == ".glb" ? api::Upload::Kind::Glb : api::Upload::Kind::GltfJson;
  const fs::path folder = path.parent_path();
  for (const auto& entry : fs::recursive_directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path() == path) continue;
    const std::string ext = entry.path().extension().string();
    if (ext == ".gltf" || ext == ".glb") continue;
    up.resources[fs::relative(entry.path(), folder).generic_string()] =
        read_file(entry.path().string());
  }
  return up;
}

}  // namespace swatchd::test
