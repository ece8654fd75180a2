// The std430 structs of the texture buffers (C++ mirrors: compute/gpu_types.hpp) and the slot
// constants (texture_slots.glsl). A kernel that samples textures includes this file BEFORE it
// declares its buffers, and textures.glsl after:
//
//   #define TEXTURE_SLOT_COUNT 17
//   #include "texture_types.glsl"
//   layout(std430, binding = BINDING_TEXTURE_TABLE) readonly buffer TextureTable  { GpuTexture textures[]; };
//   layout(std430, binding = BINDING_TEXELS) readonly buffer Texels        { uint texels[]; };
//   layout(std430, binding = BINDING_MATERIAL_SLOTS) readonly buffer MaterialSlots { GpuTextureSlot material_slots[]; };
//   #include "textures.glsl"
#ifndef SWATCHD_TEXTURE_STRUCTS
#define SWATCHD_TEXTURE_STRUCTS
#include "texture_slots.glsl"

// Level k (k < levels) is max(1, width >> k) x max(1, height >> k) texels, stored after level
// k-1 from first_texel on; one uint per texel, RGBA8, r in the low byte. Sampler codes: glTF's.
struct GpuTexture {
  int first_texel;
  int width;
  int height;
  int levels;
  int wrap_s;
  int wrap_t;
  int mag_filter;
  int min_filter;
};

// uv' = (dot(row0.xyz, vec3(uv, 1)), dot(row1.xyz, vec3(uv, 1))): KHR_texture_transform.
// row0.w = scale (normal scale, occlusion strength; else 1); row1.w = GpuTexture index, -1 = none.
struct GpuTextureSlot {
  vec4 row0;
  vec4 row1;
};

#endif
