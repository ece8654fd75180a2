// The texture slot numbers, colour spaces and glTF sampler codes, shared by GLSL and C++: this
// file is valid in both languages (integer constants only), and tests/compute/textures_test.cpp
// includes it into C++ to static_assert that every number equals api::TextureSlot's, that
// TEXTURE_SRGB_SLOT_MASK equals api::texture_slot_is_srgb, and that the sampler codes equal
// compute/textures.hpp's. Keep it that way: no vec types, no functions here.
#ifndef SWATCHD_TEXTURE_SLOTS_GLSL
#define SWATCHD_TEXTURE_SLOTS_GLSL

// api::TextureSlot, in order (material_slots[job * TEXTURE_SLOT_COUNT + slot]).
const int TEXTURE_SLOT_BASE_COLOR = 0;             // rgb sRGB, a linear
const int TEXTURE_SLOT_METALLIC_ROUGHNESS = 1;     // g roughness, b metallic
const int TEXTURE_SLOT_NORMAL = 2;                 // rgb tangent-space normal
const int TEXTURE_SLOT_OCCLUSION = 3;              // r
const int TEXTURE_SLOT_EMISSIVE = 4;               // rgb sRGB
const int TEXTURE_SLOT_SPECULAR = 5;               // a
const int TEXTURE_SLOT_SPECULAR_COLOR = 6;         // rgb sRGB
const int TEXTURE_SLOT_TRANSMISSION = 7;           // r
const int TEXTURE_SLOT_THICKNESS = 8;              // g
const int TEXTURE_SLOT_CLEARCOAT = 9;              // r
const int TEXTURE_SLOT_CLEARCOAT_ROUGHNESS = 10;   // g
const int TEXTURE_SLOT_CLEARCOAT_NORMAL = 11;      // rgb
const int TEXTURE_SLOT_IRIDESCENCE = 12;           // r
const int TEXTURE_SLOT_IRIDESCENCE_THICKNESS = 13; // g
const int TEXTURE_SLOT_SHEEN_COLOR = 14;           // rgb sRGB
const int TEXTURE_SLOT_SHEEN_ROUGHNESS = 15;       // a
const int TEXTURE_SLOT_ANISOTROPY = 16;            // rg direction, b strength
const int TEXTURE_SLOT_ENUM_COUNT = 17;            // api::kTextureSlotCount

// Bit `slot` set: the slot's rgb is sRGB-encoded (api::texture_slot_is_srgb); alpha never is.
const int TEXTURE_SRGB_SLOT_MASK = (1 << TEXTURE_SLOT_BASE_COLOR) | (1 << TEXTURE_SLOT_EMISSIVE) |
                                   (1 << TEXTURE_SLOT_SPECULAR_COLOR) |
                                   (1 << TEXTURE_SLOT_SHEEN_COLOR);

// glTF sampler codes (WebGL constants), as stored in GpuTexture.
const int SAMPLER_NEAREST = 9728;
const int SAMPLER_LINEAR = 9729;
const int SAMPLER_NEAREST_MIPMAP_NEAREST = 9984;
const int SAMPLER_LINEAR_MIPMAP_NEAREST = 9985;
const int SAMPLER_NEAREST_MIPMAP_LINEAR = 9986;
const int SAMPLER_LINEAR_MIPMAP_LINEAR = 9987;
const int SAMPLER_CLAMP_TO_EDGE = 33071;
const int SAMPLER_MIRRORED_REPEAT = 33648;
const int SAMPLER_REPEAT = 10497;

#endif
