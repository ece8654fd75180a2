#include "compute/environment_store.hpp"

#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "compute/gpu_types.hpp"
#include "compute/pipeline_cache.hpp"

namespace swatchd::compute {
namespace {

// The file: this header, the key (text), then the texels, the layout and the CDF, as the
// buffers hold them. The checksum covers the three payloads.
constexpr char kMagic[16] = "swatchd-env-pf1";
struct Header {
  char magic[16];
  std::uint64_t key_bytes, texel_bytes, layout_bytes, cdf_bytes, checksum;
};
constexpr std::uint64_t kMaxKeyBytes = 4096;
constexpr std::uint64_t kMaxPayloadBytes = std::uint64_t(1) << 30;

// Everything the prefiltered bytes depend on: the program that baked and prefiltered them (its
// build id covers the built-in maps' code, the prefilter's C++ and its shaders), the device and
// driver that ran the kernels, the map and the settings.
std::string store_key(const Device& device, const std::string& source_key,
                      const PrefilterSettings& settings) {
  const DeviceInfo& info = device.info();
  return "build " + program_build_id() + "\ndevice " + info.device_name + "\ndriver " +
         info.driver_name + " " + info.driver_info + " " + info.api_version + "\nmap " +
         source_key + "\nprefilter " + settings.key();
}

// A name of letters, digits, '-' and '.' only: "environment-builtin-studio-w1024-l6-s256-i64".
std::string file_name(const std::string& source_key, const PrefilterSettings& settings) {
  std::string name = "environment-" + source_key + "-" + settings.key();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '.') c = '-';
  return name + ".bin";
}

std::uint64_t payload_checksum(const PrefilteredEnvironment& env) {
  std::uint64_t h = checksum64(env.texels->data(), env.texels->size());
  h = checksum64(env.layout->data(), env.layout->size(), h);
  return checksum64(env.cdf->data(), env.cdf->size(), h);
}

// The environment in the file at `path`, if it is whole, unaltered and has exactly `key`.
std::optional<PrefilteredEnvironment> load_file(Device& device, const std::string& path,
                                                const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  Header h{};
  if (!in || !in.read(reinterpret_cast<char*>(&h), sizeof h)) return std::nullopt;
  if (std::memcmp(h.magic, kMagic, sizeof kMagic) != 0 || h.key_bytes != key.size() ||
      h.key_bytes > kMaxKeyBytes || h.layout_bytes != sizeof(GpuEnvLayout) || h.texel_bytes == 0 ||
      h.texel_bytes > kMaxPayloadBytes || h.texel_bytes % 16 != 0 || h.cdf_bytes == 0 ||
      h.cdf_bytes > kMaxPayloadBytes)
    return std::nullopt;
  std::string stored_key(h.key_bytes, '\0');
  if (!in.read(stored_key.data(), std::streamsize(stored_key.size())) || stored_key != key)
    return std::nullopt;
  // A file longer than its header says is not one this program wrote.
  std::error_code ec;
  const auto file_bytes = std::filesystem::file_size(path, ec);
  if (ec || file_bytes != sizeof h + h.key_bytes + h.texel_bytes + h.layout_bytes + h.cdf_bytes)
    return std::nullopt;
  PrefilteredEnvironment env;
  for (auto [buffer, bytes] :
       {std::pair{&env.texels, h.texel_bytes}, std::pair{&env.layout, h.layout_bytes},
        std::pair{&env.cdf, h.cdf_bytes}}) {
    auto b = device.create_buffer(bytes);
    if (!b) return std::nullopt;
    *buffer = std::move(*b);
    if (!in.read(static_cast<char*>((*buffer)->data()), std::streamsize(bytes)))
      return std::nullopt;
  }
  if (payload_checksum(env) != h.checksum) return std::nullopt;
  return env;
}

}  // namespace

std::string stored_environment_path(const Device& device, const std::string& source_key,
                                    const PrefilterSettings& settings) {
  if (device.cache_dir().empty() || program_build_id().empty()) return {};
  return device.cache_dir() + "/" + file_name(source_key, settings);
}

std::optional<PrefilteredEnvironment> load_stored_environment(Device& device,
                                                              const std::string& source_key,
                                                              const PrefilterSettings& settings) {
  if (program_build_id().empty()) return std::nullopt;
  const std::string key = store_key(device, source_key, settings);
  for (const std::string& dir : device.cache_read_dirs())
    if (auto env = load_file(device, dir + "/" + file_name(source_key, settings), key)) return env;
  return std::nullopt;
}

void store_environment(const Device& device, const std::string& source_key,
                       const PrefilterSettings& settings, const PrefilteredEnvironment& env) {
  const std::string path = stored_environment_path(device, source_key, settings);
  if (path.empty()) return;
  const std::string key = store_key(device, source_key, settings);
  Header h{};
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.key_bytes = key.size();
  h.texel_bytes = env.texels->size();
  h.layout_bytes = env.layout->size();
  h.cdf_bytes = env.cdf->size();
  h.checksum = payload_checksum(env);
  std::vector<std::uint8_t> file(sizeof h + key.size() + h.texel_bytes + h.layout_bytes +
                                 h.cdf_bytes);
  std::uint8_t* p = file.data();
  for (auto [data, bytes] : {std::pair<const void*, std::size_t>{&h, sizeof h},
                             {key.data(), key.size()},
                             {env.texels->data(), h.texel_bytes},
                             {env.layout->data(), h.layout_bytes},
                             {env.cdf->data(), h.cdf_bytes}}) {
    std::memcpy(p, data, bytes);
    p += bytes;
  }
  (void)write_cache_file(path, file.data(), file.size());
}

}  // namespace swatchd::compute
