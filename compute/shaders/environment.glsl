// Lookups in a prefiltered environment (see compute/environment.cpp for how it is built), by
// world direction. The including kernel declares env_texels (see equirect.glsl), `EnvLayout
// env_layout` and, in its push constants, `vec4 env_frame` = (cos a, sin a, 0, 0): the turn a
// about +Y from world directions to the map's own frame (compute/gpu_encoding.hpp,
// environment_frame: environment_rotation, and the file convention). The maps are prefiltered
// in their own frame, so a rotation is one turn of each lookup direction, never a new prefilter.
#ifndef SWATCHD_ENVIRONMENT_GLSL
#define SWATCHD_ENVIRONMENT_GLSL
#include "equirect.glsl"

// World -> the map's frame, and back. (1, 0) is exactly the identity.
vec3 env_frame(vec3 d) {
  vec2 cs = pc.env_frame.xy;
  return vec3(cs.x * d.x + cs.y * d.z, d.y, cs.x * d.z - cs.y * d.x);
}
vec3 env_unframe(vec3 d) {
  vec2 cs = pc.env_frame.xy;
  return vec3(cs.x * d.x - cs.y * d.z, d.y, cs.x * d.z + cs.y * d.x);
}

// The map coordinates of a world direction, and the world direction of map coordinates.
vec2 env_uv(vec3 world) { return direction_to_equirect(env_frame(world)); }
vec3 env_direction(vec2 uv) { return env_unframe(equirect_to_direction(uv)); }

// Prefiltered radiance for GGX roughness r in [0, 1]: linear between the two nearest levels.
vec3 env_specular(vec3 dir, float roughness) {
  int n = env_layout.counts.x;
  float lod = clamp(roughness, 0.0, 1.0) * float(n - 1);
  int i0 = min(int(floor(lod)), n - 1);
  int i1 = min(i0 + 1, n - 1);
  vec2 uv = env_uv(dir);  // once for both levels
  vec3 a = env_bilinear_uv(env_layout.spec[i0], uv);
  if (i1 == i0) return a;
  return mix(a, env_bilinear_uv(env_layout.spec[i1], uv), lod - float(i0));
}

// Cosine-weighted mean radiance around the normal: irradiance / pi.
vec3 env_irradiance(vec3 n) { return env_bilinear_uv(env_layout.irradiance, env_uv(n)); }

// The same from 9 spherical harmonics (the draft rung): a polynomial in n, clamped at 0 (a
// band-limited fit of a very bright, tiny source can ring below 0).
vec3 env_irradiance_sh(vec3 world) {
  vec3 n = env_frame(world);
  vec3 c = env_layout.sh[0].rgb * 0.282095 + env_layout.sh[1].rgb * (0.488603 * n.y) +
           env_layout.sh[2].rgb * (0.488603 * n.z) + env_layout.sh[3].rgb * (0.488603 * n.x) +
           env_layout.sh[4].rgb * (1.092548 * n.x * n.y) + env_layout.sh[5].rgb * (1.092548 * n.y * n.z) +
           env_layout.sh[6].rgb * (0.315392 * (3.0 * n.z * n.z - 1.0)) +
           env_layout.sh[7].rgb * (1.092548 * n.x * n.z) +
           env_layout.sh[8].rgb * (0.546274 * (n.x * n.x - n.y * n.y));
  return max(c, vec3(0.0));
}

// The prefiltered level nearest to the roughness, one bilinear lookup (the draft rung).
vec3 env_specular_nearest(vec3 dir, float roughness) {
  int n = env_layout.counts.x;
  int i = clamp(int(roughness * float(n - 1) + 0.5), 0, n - 1);
  return env_bilinear_uv(env_layout.spec[i], env_uv(dir));
}

// Level 0 box-filtered over about 2^lod x 2^lod texels: trilinear in the pyramid env_layout.mip
// (2 x 2 solid-angle-weighted means, compute/environment.cpp), for filtered importance sampling.
// Both levels are always read, so that SIMD lanes do not diverge.
vec3 env_box_uv(vec2 uv, float lod) {
  int n = max(env_layout.counts.y, 1);
  float l = clamp(lod, 0.0, float(n - 1));
  int i0 = min(int(l), n - 1);
  int i1 = min(i0 + 1, n - 1);
  return mix(env_bilinear_uv(env_layout.mip[i0], uv), env_bilinear_uv(env_layout.mip[i1], uv),
             l - float(i0));
}

// The pyramid level whose texels span the solid angle `omega` at uv: level 0's texel spans
// 2 pi^2 sin(theta) / (w h), and each level up four times that. `bias` is added (clamped at 0).
float env_box_lod(vec2 uv, float omega, float bias) {
  ivec4 l0 = env_layout.mip[0];
  float texel = 2.0 * PI * PI * max(sin(uv.y * PI), 1e-4) / float(l0.y * l0.z);
  return max(0.5 * log2(max(omega, 1e-12) / texel) + bias, 0.0);
}

// Unfiltered radiance seen along a ray (the background and a perfect mirror).
vec3 env_radiance(vec3 dir) { return env_bilinear_uv(env_layout.spec[0], env_uv(dir)); }

#endif
