#include "api/extension_policy.hpp"

#include <algorithm>
#include <iterator>
#include <string>

#include "api/gltf_tinygltf.hpp"
#include "api/gltf_upload.hpp"

namespace swatchd::api {
namespace upload {
namespace {

// Extensions that change how a material looks and that the swatch renders: allowed in
// extensionsRequired. Grow this list as the renderer grows.
constexpr std::string_view kDrawnExtensions[] = {
    kIor,        kSpecular,         kUnlit,       kEmissiveStrength, kTransmission,
    kVolume,     kDispersion,       kClearcoat,   kIridescence,      kSheen,
    kAnisotropy, kTextureTransform, kTextureWebp,
};

// Extensions that only concern what a sphere swatch never processes, each with the reason given
// in the warning.
struct IgnorableExtension {
  std::string_view name;
  std::string_view why;
};
constexpr IgnorableExtension kIgnorableExtensions[] = {
    {"KHR_draco_mesh_compression", "it compresses mesh data, and a swatch never reads meshes"},
    {"EXT_meshopt_compression",
     "it compresses mesh and animation data, and a swatch never reads them"},
    {"KHR_mesh_quantization", "it encodes mesh attributes, and a swatch never reads meshes"},
    {"EXT_mesh_gpu_instancing", "it instances meshes, and a swatch never reads meshes"},
    {"KHR_lights_punctual", "it adds scene lights, and a swatch is lit by its own environment"},
    {"KHR_materials_variants",
     "it maps alternative materials onto mesh primitives, and every material is swatched anyway"},
    {"KHR_animation_pointer", "it animates properties, and a swatch shows the static values"},
    {"KHR_xmp_json_ld", "it carries metadata only"},
    {"KHR_xmp", "it carries metadata only"},
};

const IgnorableExtension* find_ignorable(std::string_view name) {
  for (const auto& e : kIgnorableExtensions) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

ApiError refuse(const std::string& name, const std::string& pointer) {
  return make_error(
      ErrorCode::UnsupportedExtension,
      "extensionsRequired names " + gltf_detail::sanitize_text(name, 64) +
          ", which changes how a material looks and is not supported" +
          (name == kSpecGloss ? " (the swatch would show only the pbrMetallicRoughness "
                                "fallback; convert the asset with KHR_materials_specular "
                                "and KHR_materials_ior = 0, or do not require it)"
                              : ""),
      {}, pointer);
}

}  // namespace

bool is_drawn_extension(std::string_view name) {
  return std::find(std::begin(kDrawnExtensions), std::end(kDrawnExtensions), name) !=
         std::end(kDrawnExtensions);
}

Err check_required_extensions(const json* required, Warnings& warnings) {
  for (std::size_t i = 0; i < count_of(required); ++i) {
    const std::string name = (*required)[i].get<std::string>();
    const std::string p = at("/extensionsRequired", i);
    if (is_drawn_extension(name)) continue;
    const IgnorableExtension* ig = find_ignorable(name);
    if (ig == nullptr) return refuse(name, p);
    warnings.push_back(Warning{"required_extension_ignored",
                               "extensionsRequired names " + std::string(ig->name) +
                                   ", which a swatch ignores: " + std::string(ig->why),
                               p});
  }
  return std::nullopt;
}

}  // namespace upload

std::vector<std::string> rendered_extensions() {
  return {std::begin(upload::kDrawnExtensions), std::end(upload::kDrawnExtensions)};
}

std::vector<std::string> ignorable_required_extensions() {
  std::vector<std::string> out;
  for (const auto& e : upload::kIgnorableExtensions) out.emplace_back(e.name);
  return out;
}

}  // namespace swatchd::api
