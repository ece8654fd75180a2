// Equirectangular environment lookups, in a map's own frame. Direction d maps to
// u = 0.5 + atan(d.x, -d.z) / 2pi (u = 0.5 looks down -Z, away from the camera) and
// v = acos(d.y) / pi (v = 0 is +Y, up). The built-ins are baked in this frame. A map from a file
// is in the Khronos sample viewer's (three.js's) convention, u = 0.5 + atan(d.z, d.x) / 2pi:
// the same formula a quarter turn about +Y away, which environment.glsl's env_frame() applies to
// every world direction before it looks up, with environment_rotation.
// Every level is a plain array of vec4 texels in one buffer; filtering is done here (bilinear,
// wrapping in u, clamped in v) so results are identical on every device.
//
// The including kernel declares, before the #include:
//   layout(binding = ...) uniform samplerBuffer env_texels;
// a uniform texel buffer (RGBA32F), not a storage buffer: lavapipe fetches texels with vector
// gathers and reads storage buffers lane by lane (docs/performance.md); the floats are the same.
#ifndef SWATCHD_EQUIRECT_GLSL
#define SWATCHD_EQUIRECT_GLSL
#include "common.glsl"

vec2 direction_to_equirect(vec3 d) {
  float u = 0.5 + atan(d.x, -d.z) * (0.5 * INV_PI);
  float v = acos(clamp(d.y, -1.0, 1.0)) * INV_PI;
  return vec2(u, v);
}

vec3 equirect_to_direction(vec2 uv) {
  float phi = (uv.x - 0.5) * TWO_PI;
  float theta = uv.y * PI;
  float s = sin(theta);
  return vec3(s * sin(phi), cos(theta), -s * cos(phi));
}

vec3 env_texel(ivec4 level, int x, int y) { return texelFetch(env_texels, level.x + y * level.y + x).rgb; }

// Bilinear lookup in one level (first texel, width, height) at equirect coordinates uv.
vec3 env_bilinear_uv(ivec4 level, vec2 uv) {
  int w = level.y, h = level.z;
  float fx = uv.x * float(w) - 0.5;
  float fy = clamp(uv.y * float(h) - 0.5, 0.0, float(h - 1));
  int x0 = int(floor(fx));
  int y0 = int(floor(fy));
  float tx = fx - float(x0);
  float ty = fy - float(y0);
  // Wrap in u without %, which lavapipe turns into one scalar division per SIMD lane. For u in
  // [0, 1], x0 is in [-1, w - 1] and this equals ((x0 % w) + w) % w; the clamp keeps a NaN or
  // out-of-range u (whose pixel is NaN anyway) inside the level.
  int xc = clamp(x0, -1, w - 1);
  int xa = xc < 0 ? xc + w : xc;
  int xb = xa + 1 < w ? xa + 1 : 0;
  int yb = min(y0 + 1, h - 1);
  vec3 top = mix(env_texel(level, xa, y0), env_texel(level, xb, y0), tx);
  vec3 bottom = mix(env_texel(level, xa, yb), env_texel(level, xb, yb), tx);
  return mix(top, bottom, ty);
}

vec3 env_bilinear(ivec4 level, vec3 dir) { return env_bilinear_uv(level, direction_to_equirect(dir)); }

#endif
