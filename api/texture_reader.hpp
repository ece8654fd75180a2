// Internal to the upload reader: /samplers (each field one of glTF's enum values, api/sampler.hpp)
// and /textures (source and sampler indices in range).
#pragma once

#include <cstddef>
#include <vector>

#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"

namespace swatchd::api::upload {

// `samplers` may be nullptr (none); one SamplerSpec per entry, in order.
Err read_samplers(const json* samplers, std::vector<SamplerSpec>& out);

// `textures` may be nullptr; indices are checked against image_count and sampler_count.
Err read_textures(const json* textures, std::size_t image_count, std::size_t sampler_count,
                  std::vector<TextureSource>& out);

}  // namespace swatchd::api::upload
