// The GPU side of material textures (internal to compute/): from RenderBatch::textures (8-bit
// RGBA level 0, decoded by server/texture_decode) and the jobs' texture slots to the three
// storage buffers that compute/shaders/textures.glsl reads. Pure CPU, no Vulkan: testable alone.
//
// How to call it (vulkan_renderer.cpp, once per batch):
//
//   const TextureTables tt = build_texture_tables(batch);
//   // three storage buffers, std430, bound by the kernel as
//   //   layout(std430, binding = A) readonly buffer TextureTable  { GpuTexture textures[]; };
//   //   layout(std430, binding = B) readonly buffer Texels        { uint texels[]; };
//   //   layout(std430, binding = C) readonly buffer MaterialSlots { GpuTextureSlot
//   material_slots[]; }; copy tt.textures (sizeof(GpuTexture) each), tt.texels (4 bytes each),
//   tt.slots (sizeof(GpuTextureSlot) each) into them; jobs are indexed as in the batch, so a kernel
//   that renders job `j` calls sample_slot(uint(j), TEXTURE_SLOT_x, uv, footprint). If a dispatch
//   covers jobs [job_base, job_base + n), pass job_base + local index, not the local index.
//
// Every vector has at least one element (a 1x1 white texture, one white texel, one unbound
// slot), so the buffers can always be created and bound, even for a batch without textures.
//
// Layouts (compute/gpu_types.hpp):
//   texels:   one uint per texel, RGBA8 with r in the low byte (unpackUnorm4x8 in GLSL). Texture
//             i occupies [textures[i].first_texel, + texture_texel_count(w, h, levels)); level k
//             is max(1, w >> k) x max(1, h >> k) texels, row-major, top row first (glTF's v = 0),
//             right after level k-1.
//   textures: GpuTexture per RenderBatch::textures entry, same index; sampler codes are glTF's,
//             unknown codes replaced by the defaults (LINEAR, LINEAR_MIPMAP_LINEAR, REPEAT).
//   slots:    jobs.size() * api::kTextureSlotCount entries, [job * 17 + slot]:
//             row0 = (m00, m01, m02, scale), row1 = (m10, m11, m12, texture index or -1), where
//             uv' = (m00 u + m01 v + m02, m10 u + m11 v + m12) is KHR_texture_transform with the
//             Khronos sample renderer's rotation (texture_transform_rows), and scale is
//             normalTexture.scale / occlusionTexture.strength / clearcoatNormalTexture.scale
//             (1 for every other slot). A slot is unbound (-1) when its texture index is outside
//             RenderBatch::textures or that image is invalid (empty, wrong byte count).
//
// Mip chains: a box filter per level (exact area weights, so odd sizes are handled: 5 -> 2
// texels weighs the middle source texel half into each), computed in float from the previous
// float level (no 8-bit re-quantisation between levels); colour (srgb) textures are decoded
// to linear light first, averaged, and re-encoded with round-to-nearest in the sRGB encoding.
// Alpha is always averaged linearly and is not used as a weight (straight alpha, as
// glGenerateMipmap does). Levels run down to 1x1, at most kTextureMaxLevels.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "api/material.hpp"
#include "compute/gpu_types.hpp"
#include "compute/renderer.hpp"

namespace swatchd::compute {

// textures.glsl computes level offsets without a loop, for levels < kTextureMaxLevels
// (16384 px on a side would need 15: that is lavapipe's 2D image limit too).
inline constexpr int kTextureMaxLevels = 15;

// glTF sampler codes (WebGL constants), as in compute::TextureImage.
inline constexpr int kFilterNearest = 9728, kFilterLinear = 9729;
inline constexpr int kFilterNearestMipmapNearest = 9984, kFilterLinearMipmapNearest = 9985,
                     kFilterNearestMipmapLinear = 9986, kFilterLinearMipmapLinear = 9987;
inline constexpr int kWrapClampToEdge = 33071, kWrapMirroredRepeat = 33648, kWrapRepeat = 10497;

struct TextureTables {
  std::vector<std::uint32_t> texels;
  std::vector<GpuTexture> textures;
  std::vector<GpuTextureSlot> slots;
};

// `job_order` (optional): slot entry block i belongs to job job_order[i] (the renderer's
// variant-sorted order); empty = the batch's own order.
TextureTables build_texture_tables(const RenderBatch& batch,
                                   const std::vector<std::size_t>& job_order = {});

// ---- the pieces, exposed for tests ------------------------------------------------------------

// floor(log2(max(w, h))) + 1, capped at kTextureMaxLevels; 0 for an empty size.
int texture_level_count(int width, int height);
// Texels of levels 0..levels-1.
std::size_t texture_texel_count(int width, int height, int levels);
// Is the image usable (sizes >= 1, rgba.size() == w * h * 4)?
bool texture_image_valid(const TextureImage& image);

// RGBA8 -> one word, r in the low byte.
constexpr std::uint32_t pack_rgba8(std::uint8_t r, std::uint8_t g, std::uint8_t b, std::uint8_t a) {
  return std::uint32_t(r) | (std::uint32_t(g) << 8) | (std::uint32_t(b) << 16) |
         (std::uint32_t(a) << 24);
}

// Every level of a valid image, level 0 first (the words as stored in TextureTables::texels).
std::vector<std::uint32_t> build_mip_chain(const TextureImage& image);
void append_mip_chain(const TextureImage& image,
                      std::vector<std::uint32_t>& out);  // same, appended

// Area-weighted (box) resampling of 4-channel float pixels, w x h -> nw x nh, nw <= w, nh <= h.
std::vector<float> box_downsample(const std::vector<float>& src, int w, int h, int nw, int nh);

// The two rows of KHR_texture_transform's uv' = T * R * S * (u, v, 1) with the sample
// renderer's R (columns (cos, -sin), (sin, cos)): row0 = (c sx, s sy, ox), row1 = (-s sx, c sy,
// oy). Rotation pi/2 maps (1, 0) to (0, -1). Non-finite components fall back to the identity's. The
// texCoord override is ignored: the sphere has one UV set, every TEXCOORD_n is it.
std::array<std::array<float, 3>, 2> texture_transform_rows(const api::TextureTransform& t);

// One slot entry; texture_index < 0 gives an unbound slot (identity, scale 1, index -1).
GpuTextureSlot make_texture_slot(const api::TextureRef& ref, api::TextureSlot slot,
                                 int texture_index);

}  // namespace swatchd::compute
