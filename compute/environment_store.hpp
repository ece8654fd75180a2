// Prefiltered built-in environments kept in the cache folder (compute/pipeline_cache.hpp), so a
// worker that restarts reads the default environment instead of baking and prefiltering it
// again before it says it is ready. A file is used only if it is whole, unaltered (checksum) and
// written by this very program (its build id) on this device and driver for the same map and
// prefilter settings; anything else is ignored, and the computed environment rewrites it.
#pragma once

#include <optional>
#include <string>

#include "compute/environment.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {

// The file of `source_key` ("builtin:studio") and `settings` in the device's cache folder, or ""
// when nothing is kept (no folder, or a program without a build id to key the file on).
std::string stored_environment_path(const Device& device, const std::string& source_key,
                                    const PrefilterSettings& settings);

// The stored environment, if its file is in the cache folder or else the seed (Device::
// cache_read_dirs) and valid for this program and device.
std::optional<PrefilteredEnvironment> load_stored_environment(Device& device,
                                                              const std::string& source_key,
                                                              const PrefilterSettings& settings);

// Best effort: a file that cannot be written costs a prefilter at the next start, nothing else.
void store_environment(const Device& device, const std::string& source_key,
                       const PrefilterSettings& settings, const PrefilteredEnvironment& env);

}  // namespace swatchd::compute
