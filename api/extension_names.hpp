// The names of the glTF extensions api/ reads or warns about, spelled once.
#pragma once

#include <string_view>

namespace swatchd::api {

inline constexpr std::string_view kSpecGloss = "KHR_materials_pbrSpecularGlossiness";
inline constexpr std::string_view kUnlit = "KHR_materials_unlit";
inline constexpr std::string_view kIor = "KHR_materials_ior";
inline constexpr std::string_view kSpecular = "KHR_materials_specular";
inline constexpr std::string_view kEmissiveStrength = "KHR_materials_emissive_strength";
inline constexpr std::string_view kTransmission = "KHR_materials_transmission";
inline constexpr std::string_view kDiffuseTransmission = "KHR_materials_diffuse_transmission";
inline constexpr std::string_view kVolume = "KHR_materials_volume";
inline constexpr std::string_view kDispersion = "KHR_materials_dispersion";
inline constexpr std::string_view kClearcoat = "KHR_materials_clearcoat";
inline constexpr std::string_view kIridescence = "KHR_materials_iridescence";
inline constexpr std::string_view kSheen = "KHR_materials_sheen";
inline constexpr std::string_view kAnisotropy = "KHR_materials_anisotropy";
inline constexpr std::string_view kTextureTransform = "KHR_texture_transform";
inline constexpr std::string_view kTextureWebp = "EXT_texture_webp";

}  // namespace swatchd::api
