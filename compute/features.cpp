#include "compute/features.hpp"

#include <algorithm>
#include <cctype>

namespace swatchd::compute {
namespace {

using api::TextureSlot;

// TEXTURE_BASE_COLOR from "baseColorTexture".
std::string texture_define(TextureSlot slot) {
  std::string name = api::texture_slot_name(slot);
  if (name.size() > 7 && name.compare(name.size() - 7, 7, "Texture") == 0)
    name.resize(name.size() - 7);
  std::string out = "TEXTURE_";
  for (char c : name) {
    if (std::isupper(static_cast<unsigned char>(c)) && out.size() > 8) out += '_';
    out += char(std::toupper(static_cast<unsigned char>(c)));
  }
  return out;
}

}  // namespace

Defines feature_defines(const SwatchJob& job) {
  const api::Material& m = job.material;
  Defines d;
  auto bound = [&](TextureSlot s) { return m.texture(s).present(); };
  auto use_texture = [&](TextureSlot s) {
    if (!bound(s)) return;
    d[texture_define(s)] = "1";
    d["TEXTURES"] = "1";
  };
  if (m.unlit) {
    use_texture(TextureSlot::BaseColor);
    return d;
  }
  for (TextureSlot s : {TextureSlot::BaseColor, TextureSlot::MetallicRoughness, TextureSlot::Normal,
                        TextureSlot::Occlusion, TextureSlot::Specular, TextureSlot::SpecularColor})
    use_texture(s);
  // A texture is multiplied by its factor: with a zero factor it cannot show.
  if (std::max({m.emissive[0], m.emissive[1], m.emissive[2]}) > 0.0f && m.emissive_strength > 0.0f)
    use_texture(TextureSlot::Emissive);

  const bool dielectric = m.metallic < 1.0f || bound(TextureSlot::MetallicRoughness);
  const bool transmission = m.transmission > 0.0f && dielectric && job.ior != api::kInfiniteIorMode;
  if (transmission) {
    d["FEATURE_TRANSMISSION"] = "1";
    use_texture(TextureSlot::Transmission);
    if (m.thickness > 0.0f) {
      d["FEATURE_VOLUME"] = "1";
      use_texture(TextureSlot::Thickness);
      if (m.dispersion > 0.0f) d["FEATURE_DISPERSION"] = "1";
    }
  }
  if (m.clearcoat > 0.0f) {
    d["FEATURE_CLEARCOAT"] = "1";
    use_texture(TextureSlot::Clearcoat);
    use_texture(TextureSlot::ClearcoatRoughness);
    use_texture(TextureSlot::ClearcoatNormal);
  }
  if (std::max({m.sheen_color[0], m.sheen_color[1], m.sheen_color[2]}) > 0.0f) {
    d["FEATURE_SHEEN"] = "1";
    use_texture(TextureSlot::SheenColor);
    use_texture(TextureSlot::SheenRoughness);
  }
  if (m.iridescence > 0.0f && m.iridescence_thickness_max > 0.0f) {
    d["FEATURE_IRIDESCENCE"] = "1";
    use_texture(TextureSlot::Iridescence);
    use_texture(TextureSlot::IridescenceThickness);
  }
  // The texture multiplies the strength: at strength 0 the lobe is the isotropic one.
  if (m.anisotropy_strength > 0.0f) {
    d["FEATURE_ANISOTROPY"] = "1";
    use_texture(TextureSlot::Anisotropy);
  }
  return d;
}

Defines all_feature_defines() {
  Defines d;
  for (const char* f :
       {"FEATURE_TRANSMISSION", "FEATURE_VOLUME", "FEATURE_DISPERSION", "FEATURE_CLEARCOAT",
        "FEATURE_SHEEN", "FEATURE_IRIDESCENCE", "FEATURE_ANISOTROPY", "TEXTURES"})
    d[f] = "1";
  for (int s = 0; s < api::kTextureSlotCount; ++s) d[texture_define(api::TextureSlot(s))] = "1";
  return d;
}

std::string feature_key(const Defines& features) {
  std::string key;
  for (const auto& [name, value] : features) key += (key.empty() ? "" : ",") + name;
  return key;
}

}  // namespace swatchd::compute
