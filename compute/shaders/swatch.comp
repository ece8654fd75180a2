#version 460
// Renders every swatch of a batch in one dispatch: x, y = pixel, z = swatch (job).
// Variant defines (the pipeline cache key): MODEL_PHYSICAL or MODEL_GLTF, LUT_SIZE, and
// LIGHTING_DRAFT (the cheaper lighting of the draft rung: see shade()).
//
// Integration: split sum. Specular = prefiltered radiance(R, roughness) x E_spec(mu), with
// E_spec = f0 A + f90 B from the GGX lookup table; diffuse = irradiance/pi x baseColor x weight.
// The two layering models are defined in material.glsl.
#include "common.glsl"
#include "scene.glsl"

#if !defined(MODEL_PHYSICAL) && !defined(MODEL_GLTF)
#error "define MODEL_PHYSICAL or MODEL_GLTF"
#endif

layout(local_size_x = 8, local_size_y = 8, local_size_z = 1) in;
layout(std430, binding = 0) readonly buffer Materials { GpuMaterial materials[]; };
layout(std430, binding = 1) writeonly buffer Output { vec4 pixels[]; };
layout(std430, binding = 2) readonly buffer EnvTexels { vec4 env_texels[]; };
layout(std430, binding = 3) readonly buffer EnvLayoutBuffer { EnvLayout env_layout; };
layout(std430, binding = 4) readonly buffer Lut { vec4 lut[]; };

const int BACKGROUND_CHECKER = 0;
const int BACKGROUND_ENVIRONMENT = 1;
const int BACKGROUND_MATTE = 2;  // transparent or a colour: composited after tone mapping

layout(push_constant) uniform Push {
  int size;
  int job_base;    // first material of this dispatch
  int background;
  int aa_grid;     // 1: analytic coverage; n >= 2: silhouette pixels take n^2 samples (<= 8)
} pc;

#include "environment.glsl"
#include "material.glsl"

vec3 shade(GpuMaterial m, vec3 n, vec3 v) {
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return m.base_color.rgb;
  // N.V is kept >= 1e-4 at the silhouette: the lookup table is defined there, and no term
  // divides by it.
  float mu = clamp(dot(n, v), 1e-4, 1.0);
  ViewTerms t = view_terms(m, mu);
  float A = t.lut.x, B = t.lut.y;
#if defined(LIGHTING_DRAFT)
  // Draft: one prefiltered level (nearest roughness) and spherical-harmonic irradiance.
  vec3 radiance = env_specular_nearest(reflect(-v, n), t.roughness);
  vec3 irradiance = env_irradiance_sh(n);
#else
  vec3 radiance = env_specular(reflect(-v, n), t.roughness);
  vec3 irradiance = env_irradiance(n);
#endif
  // Single scattering is lit by the prefiltered lobe; the multiple-scattering lobe, broad and
  // cosine-like, by the irradiance.
  // max(0, .): the table's float sums leave A + B a few ulps above 1 near roughness 0, and a
  // negative energy here made radiance < 0 under a bright sun.
  float e_ms = max(1.0 - (A + B), 0.0);
  vec3 dielectric = t.weight * (t.f0 * A + B) * radiance +
                    (t.ms_dielectric * e_ms + t.diffuse_weight * t.base) * irradiance;
  vec3 metal = (t.base * A + B) * radiance + t.ms_metal * e_ms * irradiance;
  return mix(dielectric, metal, t.metallic) + m.emissive.rgb;
}

void main() {
  uvec3 id = gl_GlobalInvocationID;
  int size = pc.size;
  if (id.x >= uint(size) || id.y >= uint(size)) return;
  GpuMaterial m = materials[pc.job_base + int(id.z)];

  float fsize = float(size);
  float silhouette_px = 0.5 * fsize * TAN_SILHOUETTE / TAN_HALF_FOV;
  vec2 half_size = vec2(0.5 * fsize);
  vec2 centre = vec2(id.xy) + 0.5;
  float dist = length(centre - half_size);

  vec3 sphere = vec3(0.0);
  vec3 backdrop = vec3(0.0);
  float covered = 0.0;  // fraction of the pixel the sphere covers
  if (pc.aa_grid <= 1) {
    // Analytic coverage: the silhouette is locally a straight edge across the pixel, so a box
    // filter covers clamp(R - d + 1/2, 0, 1) of it. Shade once at the centroid of the covered
    // part and once at the centroid of the uncovered part (two evaluations at most).
    covered = clamp(silhouette_px - dist + 0.5, 0.0, 1.0);
    vec2 radial = dist > 0.0 ? (centre - half_size) / dist : vec2(0.0);
    float spread = 2.0 * TAN_HALF_FOV / fsize;
    if (covered > 0.0) {
      float r_in = covered >= 1.0 ? dist : min(0.5 * (dist - 0.5 + silhouette_px), silhouette_px - 0.01);
      vec3 d = camera_ray(half_size + radial * r_in, fsize);
      vec3 p;
      if (hit_unit_sphere(CAMERA_POS, d, p)) sphere = shade(m, normalize(p), -d);
      else covered = 0.0;  // float rounding grazed the edge: count the pixel as background
    }
    if (covered < 1.0) {
      float r_out = covered <= 0.0 ? dist : 0.5 * (silhouette_px + dist + 0.5);
      vec3 d = camera_ray(half_size + radial * r_out, fsize);
      if (pc.background == BACKGROUND_CHECKER) backdrop = checker_backdrop(CAMERA_POS, d, spread);
      else if (pc.background == BACKGROUND_ENVIRONMENT) backdrop = env_radiance(d);
    }
    sphere *= covered;
    backdrop *= 1.0 - covered;
  } else {
    // Supersampling: pixels within one pixel of the silhouette take aa_grid^2 samples.
    int grid = abs(dist - silhouette_px) < 1.0 ? min(pc.aa_grid, 8) : 1;
    float spread = 2.0 * TAN_HALF_FOV / (fsize * float(grid));
    float inv = 1.0 / float(grid * grid);
    for (int sy = 0; sy < grid; ++sy) {
      for (int sx = 0; sx < grid; ++sx) {
        vec2 s = vec2(id.xy) + (vec2(sx, sy) + 0.5) / float(grid);
        vec3 d = camera_ray(s, fsize);
        vec3 p;
        if (hit_unit_sphere(CAMERA_POS, d, p)) {
          sphere += shade(m, normalize(p), -d) * inv;
          covered += inv;
        } else if (pc.background == BACKGROUND_CHECKER) {
          backdrop += checker_backdrop(CAMERA_POS, d, spread) * inv;
        } else if (pc.background == BACKGROUND_ENVIRONMENT) {
          backdrop += env_radiance(d) * inv;
        }
      }
    }
  }
  vec4 result = pc.background == BACKGROUND_MATTE ? vec4(sphere, covered)
                                                  : vec4(sphere + backdrop, 1.0);
  pixels[int(id.z) * size * size + int(id.y) * size + int(id.x)] = result;
}
