// Lookups in a prefiltered environment (see compute/environment.cpp for how it is built).
// The including kernel declares env_texels (see equirect.glsl) and `EnvLayout env_layout`.
#ifndef SWATCHD_ENVIRONMENT_GLSL
#define SWATCHD_ENVIRONMENT_GLSL
#include "equirect.glsl"

// Prefiltered radiance for GGX roughness r in [0, 1]: linear between the two nearest levels.
vec3 env_specular(vec3 dir, float roughness) {
  int n = env_layout.counts.x;
  float lod = clamp(roughness, 0.0, 1.0) * float(n - 1);
  int i0 = min(int(floor(lod)), n - 1);
  int i1 = min(i0 + 1, n - 1);
  vec2 uv = direction_to_equirect(dir);  // once for both levels
  vec3 a = env_bilinear_uv(env_layout.spec[i0], uv);
  if (i1 == i0) return a;
  return mix(a, env_bilinear_uv(env_layout.spec[i1], uv), lod - float(i0));
}

// Cosine-weighted mean radiance around the normal: irradiance / pi.
vec3 env_irradiance(vec3 n) { return env_bilinear(env_layout.irradiance, n); }

// The same from 9 spherical harmonics (the draft rung): a polynomial in n, clamped at 0 (a
// band-limited fit of a very bright, tiny source can ring below 0).
vec3 env_irradiance_sh(vec3 n) {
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
  return env_bilinear(env_layout.spec[i], dir);
}

// Unfiltered radiance seen along a ray (the background and a perfect mirror).
vec3 env_radiance(vec3 dir) { return env_bilinear(env_layout.spec[0], dir); }

#endif
