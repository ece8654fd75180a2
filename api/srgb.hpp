// The sRGB transfer function (IEC 61966-2-1), in one place: encoded [0, 1] <-> linear [0, 1].
// The float and double overloads each compute in their own precision, so a caller gets the
// same bits it got from its own copy before (float for colours in requests, double for the
// tables built from 8-bit codes). The shaders' GLSL copy is compute/shaders/tonemap.glsl.
#pragma once

#include <cmath>

namespace swatchd::api {

inline float srgb_decode(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

inline double srgb_decode(double c) {
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

inline float srgb_encode(float x) {
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

inline double srgb_encode(double x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
}

}  // namespace swatchd::api
