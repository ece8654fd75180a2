#include "api/material.hpp"

#include <cmath>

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
    case TextureSlot::Count:
      break;
  }
  return "texture";
}

}  // namespace swatchd::api
