#version 460
// What the environment gives a plain split-sum swatch (aa 1) of one size, per pixel: the
// irradiance at the normal of the pixel's covered shading point (coverage.glsl) and each
// prefiltered level's radiance along its reflection (level 0 over the pixel's footprint). These
// depend on the size, the map and its turn only, so swatch.comp's ENV_TABLE variants (materials
// that do not perturb the normal) read them here instead of repeating the same equirect lookups
// for every swatch, with the same values: the lookups are environment.glsl's, at the same
// directions.
// Pixel i's entries are env_table[i * (levels + 1) + k]: k = 0 the irradiance, k = 1 + l level l.
// Pixels the sphere does not cover are 0.
#include "bindings.glsl"
#include "common.glsl"
#include "coverage.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_ENV_TEXELS) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std430, binding = BINDING_ENV_LAYOUT) readonly buffer EnvLayoutBuffer { EnvLayout env_layout; };
layout(std430, binding = BINDING_ENV_TABLE) writeonly buffer EnvTable { vec4 env_table[]; };

layout(push_constant) uniform Push {
  int size;
  int pad0, pad1, pad2;
  vec4 env_frame;  // world -> the environment map's frame (environment.glsl)
} pc;

#include "environment.glsl"

// The mirror as the whole pixel sees it: level 0 along the reflections of a grid of rays over
// the pixel (those that meet the sphere), which is what the reference integrates. Computed once
// per table, so it costs a swatch nothing; the lookup without a table approximates it by one
// box-filtered read (env_mirror_footprint).
const int MIRROR_GRID = 4;
vec3 pixel_mirror(uvec2 pixel, float fsize, float width, vec3 fallback) {
  vec3 sum = vec3(0.0);
  float count = 0.0;
  for (int sy = 0; sy < MIRROR_GRID; ++sy)
    for (int sx = 0; sx < MIRROR_GRID; ++sx) {
      vec3 d = camera_ray(vec2(pixel) + (vec2(sx, sy) + 0.5) / float(MIRROR_GRID), fsize);
      vec3 p;
      if (!hit_unit_sphere(CAMERA_POS, d, p)) continue;
      sum += env_mirror_footprint(env_uv(reflect(d, normalize(p))), width / float(MIRROR_GRID));
      count += 1.0;
    }
  return count > 0.0 ? sum / count : fallback;
}

void main() {
  uvec3 id = gl_GlobalInvocationID;
  int size = pc.size;
  if (id.x >= uint(size) || id.y >= uint(size)) return;
  int levels = env_layout.counts.x;
  int base = (int(id.y) * size + int(id.x)) * (levels + 1);
  float fsize = float(size);
  Coverage c = pixel_coverage(id.xy, fsize);
  vec3 d = covered_ray(c, fsize);
  vec3 p;
  if (c.covered <= 0.0 || !hit_unit_sphere(CAMERA_POS, d, p)) {
    for (int k = 0; k <= levels; ++k) env_table[base + k] = vec4(0.0);
    return;
  }
  // As swatch.comp's shade() sees the point: n = normalize(p), v = -d, R = reflect(-v, n).
  vec3 n = normalize(p);
  vec3 v = -d;
  env_table[base] = vec4(env_irradiance(n), 0.0);
  vec2 uv = env_uv(reflect(-v, n));
  // Entry 0 is the mirror over the whole pixel (env_specular() approximates it by a box).
  float width = pixel_reflection_width(p, v, 2.0 * TAN_HALF_FOV / fsize * length(p - CAMERA_POS));
  env_table[base + 1] = vec4(pixel_mirror(id.xy, fsize, width, env_mirror_footprint(uv, width)), 0.0);
  vec3 r = reflect(-v, n);
  for (int l = 1; l < levels; ++l)
    env_table[base + 1 + l] = vec4(env_bilinear_uv(env_layout.spec[l], env_uv(env_level_dir(r, n, l, levels))), 0.0);
}
