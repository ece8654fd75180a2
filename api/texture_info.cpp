#include "api/texture_info.hpp"

#include <cstdint>

#include "api/extension_policy.hpp"
#include "api/gltf_tinygltf.hpp"

namespace swatchd::api::upload {
namespace {

Err read_tex_coord(const json& obj, const std::string& pointer, int& out) {
  if (const json* tc = member(obj, "texCoord")) {
    std::uint64_t u = 0;
    SWATCHD_TRY(as_uint(*tc, at(pointer, "texCoord"), "texCoord", INT32_MAX, u));
    out = static_cast<int>(u);
  }
  return std::nullopt;
}

// KHR_texture_transform (schema: offset number[2], rotation number, scale number[2], texCoord
// integer >= 0; no range on the others, so any finite value that fits a float).
Err read_texture_transform(const json& tt, const std::string& pointer, TextureTransform& out) {
  SWATCHD_TRY(require_object(tt, pointer, kTextureTransform));
  out = TextureTransform{};
  out.present = true;
  SWATCHD_TRY(read_factor_array(tt, "offset", pointer, -HUGE_VAL, HUGE_VAL, out.offset));
  SWATCHD_TRY(read_factor(tt, "rotation", pointer, -HUGE_VAL, HUGE_VAL, out.rotation));
  SWATCHD_TRY(read_factor_array(tt, "scale", pointer, -HUGE_VAL, HUGE_VAL, out.scale));
  return read_tex_coord(tt, pointer, out.tex_coord);
}

Err read_texture_extensions(const json& exts, const std::string& e, const char* key,
                            TextureRef& out, Warnings& warnings) {
  SWATCHD_TRY(require_object(exts, e, "extensions"));
  for (const auto& [name, value] : exts.items()) {
    if (name == kTextureTransform) {
      SWATCHD_TRY(read_texture_transform(value, at(e, name), out.transform));
      continue;
    }
    warnings.push_back({"extension_not_rendered",
                        gltf_detail::sanitize_text(name, 64) + " on " + key +
                            " is not rendered: the texture is sampled without it",
                        at(e, name)});
  }
  return std::nullopt;
}

}  // namespace

Err read_texture_info(const json& obj, const char* key, const std::string& base,
                      std::size_t texture_count, Scale scale, TextureRef& out, Warnings& warnings) {
  const json* v = member(obj, key);
  if (v == nullptr) return std::nullopt;
  const std::string pointer = at(base, key);
  SWATCHD_TRY(require_object(*v, pointer, key));
  const json* index = member(*v, "index");
  if (index == nullptr)
    return invalid(at(pointer, "index"), std::string(key) + ".index is required");
  SWATCHD_TRY(
      as_index(*index, at(pointer, "index"), "index", texture_count, "texture", out.texture));
  SWATCHD_TRY(read_tex_coord(*v, pointer, out.tex_coord));
  if (scale == Scale::NormalScale) {
    SWATCHD_TRY(read_factor(*v, "scale", pointer, -HUGE_VAL, HUGE_VAL, out.scale));
  } else if (scale == Scale::OcclusionStrength) {
    SWATCHD_TRY(read_factor(*v, "strength", pointer, 0.0, 1.0, out.scale));
  }
  if (const json* exts = member(*v, "extensions")) {
    SWATCHD_TRY(read_texture_extensions(*exts, at(pointer, "extensions"), key, out, warnings));
  }
  return std::nullopt;
}

}  // namespace swatchd::api::upload
