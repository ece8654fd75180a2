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
  std::array<float, 4> specular;   // rgb colour factor, a = specular factor
  std::array<float, 4> params;     // metallic, roughness, f0 of the IOR, 1/ior (0 = infinite)
  std::array<std::uint32_t, 4> flags;
  std::array<float, 12> reserved;
};
static_assert(sizeof(GpuMaterial) == 8 * 16, "GpuMaterial must match common.glsl");

struct alignas(16) GpuEnvLayout {
  std::array<std::array<std::int32_t, 4>, 8> spec;  // (first texel, width, height, 0)
  std::array<std::int32_t, 4> irradiance;
  std::array<std::int32_t, 4> counts;               // x = specular level count
  std::array<std::int32_t, 4> cdf;                  // (marginal first, conditional first, w, h)
  std::array<std::array<float, 4>, 9> sh;           // irradiance / pi, 9 SH coefficients (rgb)
};
static_assert(sizeof(GpuEnvLayout) == 20 * 16, "GpuEnvLayout must match common.glsl");

}  // namespace swatchd::compute
