// Internal to the upload reader: /samplers (each field one of glTF's enum values, api/sampler.hpp)
// and /textures (source and sampler indices in range, and EXT_texture_webp's source).
#pragma once

#include <cstddef>
#include <vector>

#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"

namespace swatchd::api::upload {

// `samplers` may be nullptr (none); one SamplerSpec per entry, in order.
Err read_samplers(const json* samplers, std::vector<SamplerSpec>& out);

// `textures` may be nullptr; indices are checked against image_count and sampler_count. With
// EXT_texture_webp on a texture, its `source` is the image, and the core `source` its fallback
// unless `webp_required` (extensionsRequired names the extension).
Err read_textures(const json* textures, std::size_t image_count, std::size_t sampler_count,
                  bool webp_required, std::vector<TextureSource>& out);

}  // namespace swatchd::api::upload
