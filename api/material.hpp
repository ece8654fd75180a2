// A glTF material as the swatch renderer needs it: validated factors, resolved defaults,
// texture references kept (not decoded) so that later features have their slots.
#pragma once

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "api/error.hpp"

namespace swatchd::api {

// KHR_materials_ior: the default, and the value that switches on the "infinite IOR" mode.
inline constexpr double kDefaultIor = 1.5;
inline constexpr double kInfiniteIorMode = 0.0;

// f0 of a dielectric for an IOR, per KHR_materials_ior: ((ior-1)/(ior+1))^2, and exactly 1 in the
// ior = 0 mode. Computed in double; (ior-1) is exact near 1 (Sterbenz), and 1/(ior+1) cannot
// overflow for any finite double ior >= 1, so no cancellation or overflow at 1+1e-7 or FLT_MAX.
double dielectric_f0(double ior);

// Is this a valid KHR_materials_ior value? 0, or finite and >= 1.
bool is_valid_ior(double ior);

// KHR_texture_transform on one textureInfo: uv' = T(offset) R(rotation) S(scale) uv, with the
// rotation matrix of the Khronos sample renderer (see renderers.md section 1).
struct TextureTransform {
  std::array<float, 2> offset{0, 0};
  float rotation = 0.0f;  // radians
  std::array<float, 2> scale{1, 1};
  int tex_coord = -1;  // the extension's texCoord override, -1 = none
  bool present = false;
};

struct TextureRef {
  int texture = -1;    // index into glTF textures (Asset::textures), -1 = none
  int tex_coord = 0;   // TEXCOORD_n
  float scale = 1.0f;  // normalTexture.scale / occlusionTexture.strength / clearcoatNormal scale
  TextureTransform transform;
  bool present() const { return texture >= 0; }
};

// Every texture a material can sample, one slot each. The channels each slot reads and its colour
// space are glTF's: see texture_slot_is_srgb and docs/rendering.md (Textures).
enum class TextureSlot : int {
  BaseColor,             // rgb sRGB, a linear
  MetallicRoughness,     // g roughness, b metallic
  Normal,                // rgb tangent-space normal
  Occlusion,             // r
  Emissive,              // rgb sRGB
  Specular,              // a (KHR_materials_specular specularTexture)
  SpecularColor,         // rgb sRGB
  Transmission,          // r
  Thickness,             // g (KHR_materials_volume)
  Clearcoat,             // r
  ClearcoatRoughness,    // g
  ClearcoatNormal,       // rgb
  Iridescence,           // r
  IridescenceThickness,  // g
  SheenColor,            // rgb sRGB
  SheenRoughness,        // a
  Anisotropy,            // rg direction in [-1, 1] tangent space, b strength
  Count
};
inline constexpr int kTextureSlotCount = int(TextureSlot::Count);

// glTF: colour textures (baseColor, emissive, specularColor, sheenColor) are sRGB-encoded;
// every other texture is linear data.
constexpr bool texture_slot_is_srgb(TextureSlot s) {
  return s == TextureSlot::BaseColor || s == TextureSlot::Emissive ||
         s == TextureSlot::SpecularColor || s == TextureSlot::SheenColor;
}

// The JSON name of a slot's textureInfo ("baseColorTexture", "clearcoatNormalTexture", ...).
const char* texture_slot_name(TextureSlot s);

// The JSON pointer of the textureInfo a material's slot is read from
// ("/materials/2/extensions/KHR_materials_sheen/sheenColorTexture"); "" for a material < 0.
std::string slot_pointer(int material, TextureSlot slot);

inline constexpr double kInfiniteDistance = std::numeric_limits<double>::infinity();

struct Material {
  int index = -1;
  std::string name;

  // glTF 2.0 core metallic-roughness (linear factors).
  std::array<float, 4> base_color{1, 1, 1, 1};
  float metallic = 1.0f;
  float roughness = 1.0f;
  std::array<float, 3> emissive{0, 0, 0};
  float emissive_strength = 1.0f;  // KHR_materials_emissive_strength

  // KHR_materials_ior (0 = the infinite-IOR mode).
  double ior = kDefaultIor;
  // KHR_materials_specular.
  float specular = 1.0f;
  std::array<float, 3> specular_color{1, 1, 1};

  // KHR_materials_transmission.
  float transmission = 0.0f;
  // KHR_materials_volume: thickness > 0 makes the surface the boundary of a volume.
  float thickness = 0.0f;                           // in the original mesh's units
  double attenuation_distance = kInfiniteDistance;  // (0, +inf)
  std::array<float, 3> attenuation_color{1, 1, 1};
  bool volume = false;  // the extension is present
  // KHR_materials_dispersion: 20 / Abbe number; 0 = none.
  float dispersion = 0.0f;
  // KHR_materials_clearcoat (its IOR is fixed at 1.5).
  float clearcoat = 0.0f;
  float clearcoat_roughness = 0.0f;
  // KHR_materials_iridescence (thin film; thickness in nanometres).
  float iridescence = 0.0f;
  float iridescence_ior = 1.3f;
  float iridescence_thickness_min = 100.0f;
  float iridescence_thickness_max = 400.0f;
  // KHR_materials_sheen.
  std::array<float, 3> sheen_color{0, 0, 0};
  float sheen_roughness = 0.0f;
  // KHR_materials_anisotropy: strength in [0, 1]; rotation in radians, counter-clockwise from the
  // tangent (any finite value).
  float anisotropy_strength = 0.0f;
  float anisotropy_rotation = 0.0f;

  std::array<TextureRef, kTextureSlotCount> textures;
  TextureRef& texture(TextureSlot s) { return textures[std::size_t(s)]; }
  const TextureRef& texture(TextureSlot s) const { return textures[std::size_t(s)]; }

  // Material-level extensions present, sorted (the feature set of this material).
  std::vector<std::string> extensions;
  bool unlit = false;       // KHR_materials_unlit present
  bool spec_gloss = false;  // KHR_materials_pbrSpecularGlossiness present
  Warnings warnings;        // per-material warnings (spec conflicts, clamps)
};

}  // namespace swatchd::api
