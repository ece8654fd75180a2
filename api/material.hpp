// A glTF material as the swatch renderer needs it: validated factors, resolved defaults,
// texture references kept (not decoded) so that later features have their slots.
#pragma once

#include <array>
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

struct TextureRef {
  int texture = -1;      // index into glTF textures, -1 = none
  int tex_coord = 0;     // TEXCOORD_n
  float scale = 1.0f;    // normalTexture.scale / occlusionTexture.strength
  bool present() const { return texture >= 0; }
};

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

  // Texture slots (decoded only when a later feature samples them).
  TextureRef base_color_texture, metallic_roughness_texture, normal_texture, occlusion_texture,
      emissive_texture, specular_texture, specular_color_texture;

  // Material-level extensions present, sorted (the feature set of this material).
  std::vector<std::string> extensions;
  bool unlit = false;                  // KHR_materials_unlit present
  bool spec_gloss = false;             // KHR_materials_pbrSpecularGlossiness present
  Warnings warnings;                   // per-material warnings (spec conflicts, clamps)
};

}  // namespace swatchd::api
