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

const int TONEMAP_PBR_NEUTRAL = 0;
const int TONEMAP_ACES = 1;
const int TONEMAP_NONE = 2;
const int MATTE_NONE = 0;
const int MATTE_TRANSPARENT = 1;
const int MATTE_COLOR = 2;

// Linear scene-referred RGBA (premultiplied) -> tone-mapped, sRGB-encoded RGBA8, packed r in the
// low byte. A matte background (transparent, or `matte_color`, a linear display colour) is
// composited here, in display space, so that `background=#rrggbb` comes out as exactly that
// colour whatever the tone mapper. Used by tonemap.comp and by swatch.comp's OUTPUT_DISPLAY.
uint display_pixel(vec4 p, int tonemap, int matte, vec3 matte_color) {
  float alpha = matte == MATTE_NONE ? 1.0 : safe_clamp(p.a, 1.0);
  // Unpremultiply, and make NaN, negative and infinite radiance finite before any arithmetic.
  vec3 c = alpha > 0.0 ? p.rgb / alpha : vec3(0.0);
  c = vec3(safe_clamp(c.r, 1e15), safe_clamp(c.g, 1e15), safe_clamp(c.b, 1e15));
  vec3 t = tonemap == TONEMAP_PBR_NEUTRAL ? tonemap_pbr_neutral(c)
         : tonemap == TONEMAP_ACES        ? tonemap_aces(c)
                                          : clamp(c, 0.0, 1.0);
  float out_alpha = alpha;
  if (matte == MATTE_COLOR) {
    t = t * alpha + matte_color * (1.0 - alpha);
    out_alpha = 1.0;
  } else if (matte == MATTE_NONE) {
    out_alpha = 1.0;
  }
  uint r = quantize8(srgb_encode(safe_clamp(t.r, 1.0)));
  uint g = quantize8(srgb_encode(safe_clamp(t.g, 1.0)));
  uint b = quantize8(srgb_encode(safe_clamp(t.b, 1.0)));
  uint a = quantize8(out_alpha);
  return r | (g << 8) | (b << 16) | (a << 24);
}

#endif
