// What a worker keeps on disk across restarts so that start-up does not redo its compiles: a
// VkPipelineCache per device and the GGX table (compute/lookup_tables.cpp), in one folder
// (SWATCHD_PIPELINE_CACHE_DIR), plus the prefiltered built-in environments
// (compute/environment_store.hpp) and the kernels' SPIR-V (compute/spirv_cache.hpp). Every file is
// checked before use; a short, foreign or corrupt one is ignored and rewritten. A second,
// read-only folder, the seed (SWATCHD_SEED_DIR), holds the same files made at build time by
// `swatchd seed`, so that a first start with an empty or no cache folder reads them too.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace swatchd::compute {

// The folder from SWATCHD_PIPELINE_CACHE_DIR ("none": no folder), else $XDG_CACHE_HOME/swatchd,
// else $HOME/.cache/swatchd, else none (""). `env` looks a variable up (null: unset).
std::string pipeline_cache_dir(const std::function<const char*(const char*)>& env);
inline constexpr const char* kPipelineCacheDefault = "$XDG_CACHE_HOME/swatchd or ~/.cache/swatchd";

// The seed folder from SWATCHD_SEED_DIR ("none": no seed), else the one the build made beside
// the binary: <bin>/swatchd-seed in a build tree, <bin>/../share/swatchd/seed once installed,
// whichever is a folder; else none (""). `exe` is the running binary's path.
std::string seed_cache_dir(const std::function<const char*(const char*)>& env,
                           const std::string& exe);
inline constexpr const char* kSeedDirDefault =
    "swatchd-seed beside the binary, or ../share/swatchd/seed from its folder";
// The running binary's path (/proc/self/exe), or "" if it cannot be read.
std::string running_executable();

// What a VkPipelineCache header names: VkPhysicalDeviceProperties' vendorID, deviceID and
// pipelineCacheUUID.
struct PipelineCacheIdentity {
  std::uint32_t vendor = 0, device = 0;
  std::array<std::uint8_t, 16> uuid{};
};

// True when `data` starts with a VkPipelineCacheHeaderVersionOne for this device (length,
// version, vendor, device and pipelineCacheUUID), so it may be handed to the driver.
bool pipeline_cache_header_matches(const std::vector<std::uint8_t>& data,
                                   const PipelineCacheIdentity& id);

// The whole file, or nothing if it cannot be read. At most `max_bytes`.
std::optional<std::vector<std::uint8_t>> read_cache_file(const std::string& path,
                                                         std::size_t max_bytes);
// Writes through a temporary file in the same folder and renames it over `path`, so a reader
// (another worker) sees the old file or the new one, never a part. Creates the folder.
bool write_cache_file(const std::string& path, const void* data, std::size_t bytes);

// "pipelines-<vendor>-<device>-<uuid>.bin": one file per device model and driver build.
std::string pipeline_cache_file_name(const PipelineCacheIdentity& id);

// FNV-1a over bytes, for cache keys (not for security).
std::uint64_t fnv1a(const void* data, std::size_t bytes,
                    std::uint64_t seed = 1469598103934665603ull);
// FNV-1a's step over 8-byte words (then the tail bytes): a checksum of megabytes of cached
// texels in milliseconds, catching a damaged file (not for security).
std::uint64_t checksum64(const void* data, std::size_t bytes,
                         std::uint64_t seed = 1469598103934665603ull);

// The running program's GNU build id in hex (the linker's hash of its code and data, embedded
// shaders included), or "" if it was linked without one: what keys files whose content only
// this build's code computes.
const std::string& program_build_id();

}  // namespace swatchd::compute
