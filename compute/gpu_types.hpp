// C++ mirrors of the std430 structs in compute/shaders/common.glsl.
#pragma once

#include <array>
#include <cstdint>

namespace swatchd::compute {

inline constexpr std::uint32_t kMaterialIorInfinite = 1u;
inline constexpr std::uint32_t kMaterialUnlit = 2u;

struct alignas(16) GpuMaterial {
  std::array<float, 4> base_color;
  std::array<float, 4> emissive;
  std::array<float, 4> specular;  // rgb colour factor, a = specular factor
  std::array<float, 4> params;    // metallic, roughness, f0 of the IOR, 1/ior (0 = infinite)
  std::array<std::uint32_t, 4> flags;
  std::array<float, 4>
      transmission;  // transmission factor, thickness (0 = thin-walled), dispersion, ior
  std::array<float, 4> attenuation;  // rgb extinction coefficient sigma = -ln(c)/d (finite), unused
  std::array<float, 4> clearcoat;    // factor, roughness, 0, 0
  std::array<float, 4> iridescence;  // factor, film ior, thickness min, max (nm)
  std::array<float, 4> sheen;        // rgb colour, roughness
  std::array<float, 4> anisotropy;   // strength, cos and sin of the rotation, 0
  std::array<float, 4> reserved1;
};
static_assert(sizeof(GpuMaterial) == 12 * 16, "GpuMaterial must match common.glsl");

// A texture in the texel buffer: level k (k < levels) is max(1, width >> k) x max(1, height >> k)
// texels, stored after level k-1; one uint per texel, RGBA8 (r in the low byte). The sampler
// codes are glTF's (see compute::TextureImage).
struct alignas(16) GpuTexture {
  std::int32_t first_texel, width, height, levels;
  std::int32_t wrap_s, wrap_t, mag_filter, min_filter;
};
static_assert(sizeof(GpuTexture) == 2 * 16, "GpuTexture must match textures.glsl");

// One texture slot of one job: uv' = (row0.xyz . (u, v, 1), row1.xyz . (u, v, 1)), the
// KHR_texture_transform matrix; row0.w = scale (normal scale, occlusion strength, else 1);
// row1.w = index into the GpuTexture buffer as a float, -1 = unbound.
struct alignas(16) GpuTextureSlot {
  std::array<float, 4> row0;
  std::array<float, 4> row1;
};
static_assert(sizeof(GpuTextureSlot) == 2 * 16, "GpuTextureSlot must match textures.glsl");

struct alignas(16) GpuEnvLayout {
  std::array<std::array<std::int32_t, 4>, 8> spec;  // (first texel, width, height, 0)
  std::array<std::int32_t, 4> irradiance;
  std::array<std::int32_t, 4> counts;      // x = specular level count
  std::array<std::int32_t, 4> cdf;         // (marginal first, conditional first, w, h)
  std::array<std::array<float, 4>, 9> sh;  // irradiance / pi, 9 SH coefficients (rgb)
  // The box-filtered (2 x 2, solid-angle weighted) pyramid of level 0, for filtered importance
  // sampling: mip[0] = spec[0], mip[i] = (first texel, width, height, 0); counts[1] levels.
  std::array<std::array<std::int32_t, 4>, 12> mip;
};
static_assert(sizeof(GpuEnvLayout) == 32 * 16, "GpuEnvLayout must match common.glsl");

}  // namespace swatchd::compute
