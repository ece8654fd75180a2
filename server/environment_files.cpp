#include "server/environment_files.hpp"

#include <algorithm>
#include <cstddef>
#include <cstdio>
#include <filesystem>

#include "server/image_io.hpp"

namespace swatchd::server {

namespace fs = std::filesystem;

std::vector<std::string> environment_file_names(const std::string& dir) {
  std::vector<std::string> out;
  if (dir.empty()) return out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const auto ext = e.path().extension().string();
    if (ext == ".hdr" || ext == ".exr") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<compute::EnvironmentFile> find_environment_file(const std::string& dir,
                                                              const std::string& name,
                                                              const api::Limits& limits) {
  if (dir.empty()) return std::nullopt;
  for (const char* ext : {".hdr", ".exr"}) {
    const fs::path p = fs::path(dir) / (name + ext);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) continue;
    const auto size = fs::file_size(p, ec);
    if (ec) continue;
    const auto mtime = fs::last_write_time(p, ec).time_since_epoch().count();
    if (ec) continue;
    compute::EnvironmentFile f;
    f.path = p.string();
    f.key = "dir:" + name + ext + ":" + std::to_string(size) + ":" + std::to_string(mtime);
    f.max_side = limits.max_environment_side;
    return f;
  }
  return std::nullopt;
}

api::Expected<std::shared_ptr<const compute::EnvironmentImage>> load_environment_file(
    const compute::EnvironmentFile& file) {
  const auto unreadable = [&] {
    return api::make_error(api::ErrorCode::Internal,
                           "environment: the map file of --env-dir could not be read",
                           "environment");
  };
  api::Limits limits;
  limits.max_environment_bytes = std::size_t(1) << 30;
  limits.max_environment_side = file.max_side;
  std::FILE* f = std::fopen(file.path.c_str(), "rb");
  if (!f) return unreadable();
  std::string bytes;
  char buf[1 << 16];
  std::size_t got = 0;
  // One byte past the limit is enough for decode_environment to refuse the file by its size.
  while (bytes.size() <= limits.max_environment_bytes &&
         (got = std::fread(buf, 1, sizeof buf, f)) > 0)
    bytes.append(buf, got);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) return unreadable();
  auto image = decode_environment(bytes, limits, file.key);
  if (!image) return image.error();
  return std::shared_ptr<const compute::EnvironmentImage>(std::move(*image));
}

}  // namespace swatchd::server
