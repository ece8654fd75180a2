// Display transforms: tone mapping operators and the piecewise sRGB transfer function.
#ifndef SWATCHD_TONEMAP_GLSL
#define SWATCHD_TONEMAP_GLSL
#include "common.glsl"

// Khronos PBR Neutral (https://github.com/KhronosGroup/ToneMapping, reference constants).
vec3 tonemap_pbr_neutral(vec3 color) {
  const float start_compression = 0.8 - 0.04;
  const float desaturation = 0.15;
  float x = min(color.r, min(color.g, color.b));
  float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
  color -= offset;
  float peak = max3(color);
  if (peak < start_compression) return color;
  const float d = 1.0 - start_compression;
  float new_peak = 1.0 - d * d / (peak + d - start_compression);
  color *= new_peak / peak;
  float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
  return mix(color, vec3(new_peak), g);
}

// ACES filmic, Stephen Hill's fit of the RRT + sRGB ODT (no exposure boost).
vec3 tonemap_aces(vec3 color) {
  const mat3 input_matrix = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383,
                                 0.04823, 0.01566, 0.83777);
  const mat3 output_matrix = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276,
                                  -0.07367, -0.00605, 1.07602);
  vec3 v = input_matrix * color;
  vec3 a = v * (v + 0.0245786) - 0.000090537;
  vec3 b = v * (0.983729 * v + 0.4329510) + 0.238081;
  return clamp(output_matrix * (a / b), 0.0, 1.0);
}

// IEC 61966-2-1 sRGB encoding (piecewise: linear toe, 2.4 power), not gamma 2.2.
float srgb_encode(float x) {
  return x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1.0 / 2.4) - 0.055;
}

// NaN-safe 8-bit quantisation: NaN and negatives -> 0, > 1 -> 255.
uint quantize8(float x) { return uint(safe_clamp(x, 1.0) * 255.0 + 0.5); }

#endif
