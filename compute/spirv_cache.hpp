// The SPIR-V of each kernel variant kept in the cache folder (compute/pipeline_cache.hpp), so a
// restart that meets a variant again skips glslang (about 430 million instructions for the plain
// swatch variant) and hands the driver the module at once; Mesa's own cache then holds the
// compiled code. A file is used only if its size, key (the program's build id, which covers
// glslang and the embedded shaders, and the variant key) and checksum match; anything else is
// ignored and rewritten.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace swatchd::compute {

// The file of `variant` (compute/shader_compiler.hpp's variant_key) in `cache_dir`, or "" when
// nothing is kept (no folder, or a program without a build id).
std::string spirv_cache_path(const std::string& cache_dir, const std::string& variant);

std::optional<std::vector<std::uint32_t>> load_cached_spirv(const std::string& cache_dir,
                                                            const std::string& variant);

// Best effort: a file that cannot be written costs glslang at the next start, nothing else.
void store_cached_spirv(const std::string& cache_dir, const std::string& variant,
                        const std::vector<std::uint32_t>& spirv);

}  // namespace swatchd::compute
