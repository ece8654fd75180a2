#include "api/material.hpp"

#include <cmath>

#include "api/extension_names.hpp"

namespace swatchd::api {

double dielectric_f0(double ior) {
  if (ior == kInfiniteIorMode) return 1.0;  // the mode flag: Fresnel is exactly 1
  const double r = (ior - 1.0) / (ior + 1.0);
  return r * r;
}

bool is_valid_ior(double ior) {
  return ior == kInfiniteIorMode || (std::isfinite(ior) && ior >= 1.0);
}

const char* texture_slot_name(TextureSlot s) {
  switch (s) {
    case TextureSlot::BaseColor:
      return "baseColorTexture";
    case TextureSlot::MetallicRoughness:
      return "metallicRoughnessTexture";
    case TextureSlot::Normal:
      return "normalTexture";
    case TextureSlot::Occlusion:
      return "occlusionTexture";
    case TextureSlot::Emissive:
      return "emissiveTexture";
    case TextureSlot::Specular:
      return "specularTexture";
    case TextureSlot::SpecularColor:
      return "specularColorTexture";
    case TextureSlot::Transmission:
      return "transmissionTexture";
    case TextureSlot::Thickness:
      return "thicknessTexture";
    case TextureSlot::Clearcoat:
      return "clearcoatTexture";
    case TextureSlot::ClearcoatRoughness:
      return "clearcoatRoughnessTexture";
    case TextureSlot::ClearcoatNormal:
      return "clearcoatNormalTexture";
    case TextureSlot::Iridescence:
      return "iridescenceTexture";
    case TextureSlot::IridescenceThickness:
      return "iridescenceThicknessTexture";
    case TextureSlot::SheenColor:
      return "sheenColorTexture";
    case TextureSlot::SheenRoughness:
      return "sheenRoughnessTexture";
    case TextureSlot::Anisotropy:
      return "anisotropyTexture";
    case TextureSlot::Count:
      break;
  }
  return "texture";
}

std::string slot_pointer(int material, TextureSlot slot) {
  if (material < 0) return "";
  const std::string m = "/materials/" + std::to_string(material);
  const std::string name = texture_slot_name(slot);
  const auto ext = [&](std::string_view e) {
    return m + "/extensions/" + std::string(e) + "/" + name;
  };
  switch (slot) {
    case TextureSlot::BaseColor:
    case TextureSlot::MetallicRoughness:
      return m + "/pbrMetallicRoughness/" + name;
    case TextureSlot::Normal:
    case TextureSlot::Occlusion:
    case TextureSlot::Emissive:
      return m + "/" + name;
    case TextureSlot::Specular:
    case TextureSlot::SpecularColor:
      return ext(kSpecular);
    case TextureSlot::Transmission:
      return ext(kTransmission);
    case TextureSlot::Thickness:
      return ext(kVolume);
    case TextureSlot::Clearcoat:
    case TextureSlot::ClearcoatRoughness:
    case TextureSlot::ClearcoatNormal:
      return ext(kClearcoat);
    case TextureSlot::Iridescence:
    case TextureSlot::IridescenceThickness:
      return ext(kIridescence);
    case TextureSlot::SheenColor:
    case TextureSlot::SheenRoughness:
      return ext(kSheen);
    case TextureSlot::Anisotropy:
      return ext(kAnisotropy);
    case TextureSlot::Count:
      break;
  }
  return m;
}

}  // namespace swatchd::api
