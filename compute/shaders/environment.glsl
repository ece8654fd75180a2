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

// Unfiltered radiance seen along a ray (the background and a perfect mirror).
vec3 env_radiance(vec3 dir) { return env_bilinear(env_layout.spec[0], dir); }

#endif
