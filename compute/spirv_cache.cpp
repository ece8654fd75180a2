#include "compute/spirv_cache.hpp"

#include <cstdio>
#include <cstring>

#include "compute/pipeline_cache.hpp"

namespace swatchd::compute {
namespace {

// The file: this header, the key (text), then the SPIR-V words. The checksum covers the words.
constexpr char kMagic[16] = "swatchd-spirv-1";
struct Header {
  char magic[16];
  std::uint64_t key_bytes, words, checksum;
};
constexpr std::size_t kMaxFileBytes = std::size_t(16) << 20;

std::string file_key(const std::string& variant) {
  return "build " + program_build_id() + "\nvariant " + variant;
}

}  // namespace

std::string spirv_cache_path(const std::string& cache_dir, const std::string& variant) {
  if (cache_dir.empty() || program_build_id().empty()) return {};
  const std::string key = file_key(variant);
  char name[40];
  std::snprintf(name, sizeof name, "spirv-%016llx.bin",
                static_cast<unsigned long long>(fnv1a(key.data(), key.size())));
  return cache_dir + "/" + name;
}

std::optional<std::vector<std::uint32_t>> load_cached_spirv(const std::string& cache_dir,
                                                            const std::string& variant) {
  const std::string path = spirv_cache_path(cache_dir, variant);
  if (path.empty()) return std::nullopt;
  auto file = read_cache_file(path, kMaxFileBytes);
  if (!file || file->size() < sizeof(Header)) return std::nullopt;
  Header h;
  std::memcpy(&h, file->data(), sizeof h);
  const std::string key = file_key(variant);
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.key_bytes != key.size() ||
      h.words == 0 || file->size() != sizeof h + h.key_bytes + h.words * 4 ||
      std::memcmp(file->data() + sizeof h, key.data(), key.size()) != 0)
    return std::nullopt;
  std::vector<std::uint32_t> spirv(h.words);
  std::memcpy(spirv.data(), file->data() + sizeof h + key.size(), h.words * 4);
  if (checksum64(spirv.data(), h.words * 4) != h.checksum) return std::nullopt;
  return spirv;
}

void store_cached_spirv(const std::string& cache_dir, const std::string& variant,
                        const std::vector<std::uint32_t>& spirv) {
  const std::string path = spirv_cache_path(cache_dir, variant);
  if (path.empty() || spirv.empty()) return;
  const std::string key = file_key(variant);
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.key_bytes = key.size();
  h.words = spirv.size();
  h.checksum = checksum64(spirv.data(), spirv.size() * 4);
  std::vector<std::uint8_t> file(sizeof h + key.size() + spirv.size() * 4);
  std::memcpy(file.data(), &h, sizeof h);
  std::memcpy(file.data() + sizeof h, key.data(), key.size());
  std::memcpy(file.data() + sizeof h + key.size(), spirv.data(), spirv.size() * 4);
  (void)write_cache_file(path, file.data(), file.size());
}

}  // namespace swatchd::compute
