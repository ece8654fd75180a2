// The maps of --env-dir, selectable by file stem (`environment=NAME` for NAME.hdr or NAME.exr).
// The server only looks a name up (a stat(), no read); the renderer reads and decodes the file
// through load_environment_file, and only when its environment cache misses
// (compute/environment_cache.hpp), so a map in use costs a request nothing more.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/limits.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server {

// The stems of the .hdr/.exr files in `dir`, sorted; empty when dir is empty or unreadable.
std::vector<std::string> environment_file_names(const std::string& dir);

// NAME.hdr, else NAME.exr, in `dir`, keyed by name, size and modification time; nullopt when
// neither is a regular file. `name` must already be validated to [A-Za-z0-9_-]{1,64}, so it cannot
// leave the directory.
std::optional<compute::EnvironmentFile> find_environment_file(const std::string& dir,
                                                              const std::string& name,
                                                              const api::Limits& limits);

// The renderer's loader (compute::RendererConfig::load_environment_file): reads and decodes the
// file within its side limit. The operator's files may be larger than an upload may be.
api::Expected<std::shared_ptr<const compute::EnvironmentImage>> load_environment_file(
    const compute::EnvironmentFile& file);

}  // namespace swatchd::server
