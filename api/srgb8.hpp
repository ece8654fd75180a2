// 8-bit codes <-> linear floats, exactly: the sRGB transfer (api/srgb.hpp) for colour, and the
// plain unorm8 scale for data and alpha. Used wherever texels are decoded, filtered and
// re-encoded (server/texture_decode.cpp, compute/textures.cpp).
#pragma once

#include <array>
#include <cstdint>

namespace swatchd::api {

// The linear value of every 8-bit sRGB code (computed in double, stored as float).
const std::array<float, 256>& srgb8_to_linear_table();
inline float srgb8_to_linear(std::uint8_t code) {
  return srgb8_to_linear_table()[code];
}

// Linear -> the nearest 8-bit sRGB code, rounding in the encoded domain; <= 0 and NaN -> 0,
// >= 1 -> 255.
std::uint8_t linear_to_srgb8(float linear);

// [0, 1] -> round(v x 255); <= 0 and NaN -> 0, >= 1 -> 255.
std::uint8_t linear_to_unorm8(float v);

}  // namespace swatchd::api
