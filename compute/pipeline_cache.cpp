#include "compute/pipeline_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace swatchd::compute {

std::string pipeline_cache_dir(const std::function<const char*(const char*)>& env) {
  if (const char* dir = env("SWATCHD_PIPELINE_CACHE_DIR"))
    return std::string(dir) == "none" ? std::string() : std::string(dir);
  if (const char* xdg = env("XDG_CACHE_HOME"); xdg && *xdg) return std::string(xdg) + "/swatchd";
  if (const char* home = env("HOME"); home && *home) return std::string(home) + "/.cache/swatchd";
  return {};
}

bool pipeline_cache_header_matches(const std::vector<std::uint8_t>& data,
                                   const PipelineCacheIdentity& id) {
  // VkPipelineCacheHeaderVersionOne: length, version (1), vendorID, deviceID (4 bytes each),
  // then the 16-byte UUID.
  constexpr std::size_t kHeader = 16 + 16;
  if (data.size() < kHeader) return false;
  std::uint32_t words[4];
  std::memcpy(words, data.data(), sizeof words);
  return words[0] >= kHeader && words[0] <= data.size() && words[1] == 1u &&
         words[2] == id.vendor && words[3] == id.device &&
         std::memcmp(data.data() + 16, id.uuid.data(), id.uuid.size()) == 0;
}

std::optional<std::vector<std::uint8_t>> read_cache_file(const std::string& path,
                                                         std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || std::size_t(size) > max_bytes) return std::nullopt;
  std::vector<std::uint8_t> data(static_cast<std::size_t>(size));
  in.seekg(0);
  if (!in.read(reinterpret_cast<char*>(data.data()), size)) return std::nullopt;
  return data;
}

bool write_cache_file(const std::string& path, const void* data, std::size_t bytes) {
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    out.write(static_cast<const char*>(data), std::streamsize(bytes));
    if (!out.flush()) {
      std::filesystem::remove(tmp, ec);
      return false;
    }
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) std::filesystem::remove(tmp, ec);
  return !ec;
}

std::string pipeline_cache_file_name(const PipelineCacheIdentity& id) {
  char head[48];
  std::snprintf(head, sizeof head, "pipelines-%04x-%04x-", id.vendor, id.device);
  std::string name = head;
  for (std::uint8_t b : id.uuid) {
    char hex[3];
    std::snprintf(hex, sizeof hex, "%02x", b);
    name += hex;
  }
  return name + ".bin";
}

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t seed) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  std::uint64_t h = seed;
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace swatchd::compute
