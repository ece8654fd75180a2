// Internal to the upload reader: one glTF material read from the JSON into an api::Material,
// core fields first, then one reader per extension the swatch draws, then the spec conflicts
// that still render (material_conflicts). The JSON, not tinygltf::Material, is read: tinygltf
// falls back to defaults on a wrong type and knows no JSON pointers (docs/upload.md).
#pragma once

#include <cstddef>

#include "api/json_read.hpp"
#include "api/material.hpp"

namespace swatchd::api::upload {

// /materials/<index>; texture indices are checked against texture_count.
Err read_material(const json& m, std::size_t index, std::size_t texture_count, Material& out);

// The spec conflicts of a material read so far (`exts` is its extensions object, at pointer
// `e`): sets unlit / spec_gloss, adds the warnings, and zeroes a dispersion without a volume.
void resolve_spec_conflicts(const json& m, const json& exts, const std::string& e, Material& out);

}  // namespace swatchd::api::upload
