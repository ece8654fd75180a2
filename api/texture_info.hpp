// Internal to the upload reader: a material's textureInfo (core, normalTextureInfo with scale,
// occlusionTextureInfo with strength) and the KHR_texture_transform on it, read into a TextureRef.
#pragma once

#include <cstddef>
#include <string>

#include "api/json_read.hpp"
#include "api/material.hpp"

namespace swatchd::api::upload {

// Which extra factor the textureInfo carries: none, normalTexture.scale (any finite number) or
// occlusionTexture.strength ([0, 1]).
enum class Scale { None, NormalScale, OcclusionStrength };

// obj[key] as a textureInfo, if present: index (required, < texture_count), texCoord, the scale
// and KHR_texture_transform. Other extensions on it get an extension_not_rendered warning.
Err read_texture_info(const json& obj, const char* key, const std::string& base,
                      std::size_t texture_count, Scale scale, TextureRef& out, Warnings& warnings);

}  // namespace swatchd::api::upload
