// Lookups in a prefiltered environment (see compute/environment.cpp for how it is built), by
// world direction. The including kernel declares env_texels (see equirect.glsl), `EnvLayout
// env_layout` and, in its push constants, `vec4 env_frame` = (cos a, sin a, 0, 0): the turn a
// about +Y from world directions to the map's own frame (compute/gpu_encoding.hpp,
// environment_frame: environment_rotation, and the file convention). The maps are prefiltered
// in their own frame, so a rotation is one turn of each lookup direction, never a new prefilter.
#ifndef SWATCHD_ENVIRONMENT_GLSL
#define SWATCHD_ENVIRONMENT_GLSL
#include "equirect.glsl"

// Fitted against the reference (64 x 64, model=physical, studio and empty_warehouse_01_1k.hdr;
// docs/quality.md, "The preview rung's lookups"):
const float PIXEL_LOBE_K = 0.2;  // the pixel's box as a lobe: alpha^2 += (k width)^2
const float MIRROR_BOX_C = 0.5;  // the mirror's box: (c width)^2 of solid angle
const float LOBE_BEND = 0.9;     // a level of roughness r is read toward n by LOBE_BEND r^4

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

// Level selection for a GGX lobe of `roughness` seen over a pixel whose reflected directions span
// `width` radians (pixel_reflection_width, scene.glsl): the split sum point-samples the lobe at
// one direction, the reference integrates it over the pixel. Each lobe is measured by alpha^2
// (GGX's half maximum in reflected angle is about 1.29 alpha wide), and the pixel's box adds
// (k width)^2 to it. Entry 0 is not the bare level 0 but the mirror over the pixel's footprint
// (env_mirror_footprint), which stands for alpha^2 = (k width)^2; between it and level 1 the
// weight goes with the lobe's own alpha^2. Returned: i + weight of level i + 1.
float env_lod(float roughness, float width, int n) {
  float a = roughness * roughness;
  float f = PIXEL_LOBE_K * width;
  float x = a * a, xf = f * f;
  float xe = x + xf;
  float step = 1.0 / float(n - 1);
  float a1 = step * step;
  if (xe < a1 * a1) return x / (a1 * a1 - xf);
  // Above level 1: between the levels of the lobe's effective roughness, linear in alpha.
  float r = min(sqrt(sqrt(xe)), 1.0);
  float i = min(floor(r * float(n - 1)), float(n - 2));
  float r0 = i * step, r1 = r0 + step;
  return i + clamp((r * r - r0 * r0) / (r1 * r1 - r0 * r0), 0.0, 1.0);
}

// Level 0 box-filtered over the pixel's reflected footprint (`width`, radians): the mirror as the
// pixel sees it.
vec3 env_mirror_footprint(vec2 uv, float width) {
  float w = MIRROR_BOX_C * width;
  return env_box_uv(uv, env_box_lod(uv, w * w, 0.0));
}

// The direction level `level` of `count` is read along for the mirror direction r at normal n:
// bent toward n as the level's lobe roughens. Off normal incidence a rough GGX lobe (times the
// cosine) leans from the mirror direction toward the normal; the levels are prefiltered at
// v = n, where it does not. Measured: gold r1 9.25 -> 2.53/255 under studio.
vec3 env_level_dir(vec3 r, vec3 n, int level, int count) {
  float rl = float(level) / float(count - 1);
  return normalize(mix(r, n, LOBE_BEND * (rl * rl) * (rl * rl)));
}

// Prefiltered radiance for GGX roughness r in [0, 1] over a pixel whose reflections span `width`:
// linear between the two nearest entries (env_lod), each read along its env_level_dir.
vec3 env_specular(vec3 dir, vec3 n, float roughness, float width) {
  int count = env_layout.counts.x;
  float lod = env_lod(roughness, width, count);
  int i0 = min(int(floor(lod)), count - 1);
  int i1 = min(i0 + 1, count - 1);
  vec3 a = i0 == 0 ? env_mirror_footprint(env_uv(dir), width)
                   : env_bilinear_uv(env_layout.spec[i0], env_uv(env_level_dir(dir, n, i0, count)));
  if (i1 == i0) return a;
  return mix(a, env_bilinear_uv(env_layout.spec[i1], env_uv(env_level_dir(dir, n, i1, count))),
             lod - float(i0));
}

// The prefiltered level of `count` nearest to the roughness (the draft lighting's one level).
int env_nearest_level(float roughness, int count) {
  return clamp(int(roughness * float(count - 1) + 0.5), 0, count - 1);
}

// The prefiltered level nearest to the roughness, one lookup (the draft lighting): along its
// env_level_dir, level 0 over the pixel's footprint, as env_specular() reads them.
vec3 env_specular_nearest(vec3 dir, vec3 n, float roughness, float width) {
  int count = env_layout.counts.x;
  int i = env_nearest_level(roughness, count);
  if (i == 0) return env_mirror_footprint(env_uv(dir), width);
  return env_bilinear_uv(env_layout.spec[i], env_uv(env_level_dir(dir, n, i, count)));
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

// Unfiltered radiance seen along a ray (the background and a perfect mirror).
vec3 env_radiance(vec3 dir) { return env_bilinear_uv(env_layout.spec[0], env_uv(dir)); }

#endif
