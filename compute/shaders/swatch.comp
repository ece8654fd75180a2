#version 460
// Renders every swatch of a batch in one dispatch: x, y = pixel, z = swatch (job).
// Variant defines (the pipeline cache key): MODEL_PHYSICAL or MODEL_GLTF, LUT_SIZE.
//
// Integration: split sum. Specular = prefiltered radiance(R, roughness) x E_spec(mu), with
// E_spec = f0 A + f90 B from the GGX lookup table; diffuse = irradiance/pi x baseColor x weight.
//   MODEL_PHYSICAL: the diffuse weight is 1 - max(E_spec), E_spec including multiple-scattering
//                   compensation (Fdez-Aguera 2019, "A Multiple-Scattering Microfacet Model for
//                   Real-Time Image-based Lighting"), so a white furnace returns exactly 1.
//   MODEL_GLTF:     Appendix B as written: single scattering, diffuse weighted per light
//                   direction by 1 - specular max(F(V.H)), integrated over the cosine lobe (Dd).
#include "common.glsl"
#include "brdf.glsl"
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

// Bilinear lookup of (A, B, Dd) at grid coordinates mu * (n-1), roughness * (n-1).
vec3 lut_lookup(float mu, float roughness) {
  float fx = clamp(mu, 0.0, 1.0) * float(LUT_SIZE - 1);
  float fy = clamp(roughness, 0.0, 1.0) * float(LUT_SIZE - 1);
  int x0 = min(int(fx), LUT_SIZE - 2);
  int y0 = min(int(fy), LUT_SIZE - 2);
  float tx = fx - float(x0), ty = fy - float(y0);
  vec3 a = mix(lut[y0 * LUT_SIZE + x0].xyz, lut[y0 * LUT_SIZE + x0 + 1].xyz, tx);
  vec3 b = mix(lut[(y0 + 1) * LUT_SIZE + x0].xyz, lut[(y0 + 1) * LUT_SIZE + x0 + 1].xyz, tx);
  return mix(a, b, ty);
}

// Multiple-scattering compensation (Fdez-Aguera 2019): adds the energy a single-scattering lobe
// of directional albedo e_ss = A + B loses, tinted by the lobe's average Fresnel f_avg.
vec3 add_multiple_scattering(vec3 fss_ess, vec3 f_avg, float e_ss) {
  float e_ms = 1.0 - e_ss;
  return fss_ess + fss_ess * f_avg * e_ms / (1.0 - f_avg * e_ms);
}

vec3 shade(GpuMaterial m, vec3 n, vec3 v) {
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return m.base_color.rgb;
  // N.V is kept >= 1e-4 at the silhouette: the lookup table is defined there, and no term
  // divides by it.
  float mu = clamp(dot(n, v), 1e-4, 1.0);
  float roughness = clamp(m.params.y, 0.0, 1.0);
  float metallic = clamp(m.params.x, 0.0, 1.0);
  vec3 base = m.base_color.rgb;
  float weight = m.specular.a;  // KHR_materials_specular specularFactor
  vec3 f0 = dielectric_f0(m);   // min(f0_ior * specularColor, 1)

  vec3 abd = lut_lookup(mu, roughness);
  float A = abd.x, B = abd.y, Dd = abd.z;
  vec3 radiance = env_specular(reflect(-v, n), roughness);
  vec3 irradiance = env_irradiance(n);

  vec3 e_dielectric = weight * (f0 * A + B);  // f0' = weight f0, f90' = weight
  vec3 e_metal = base * A + B;                // f0 = baseColor, f90 = 1
#if defined(MODEL_PHYSICAL)
  e_dielectric = add_multiple_scattering(e_dielectric, weight * (f0 + (1.0 - f0) / 21.0), A + B);
  e_metal = add_multiple_scattering(e_metal, base + (1.0 - base) / 21.0, A + B);
  float diffuse_weight = 1.0 - max3(e_dielectric);
#else
  // max over channels of F = f0 + (1 - f0) s is reached at the largest f0 (monotone in f0).
  float diffuse_weight = 1.0 - weight * (max3(f0) * (1.0 - Dd) + Dd);
#endif
  vec3 dielectric = e_dielectric * radiance + max(diffuse_weight, 0.0) * base * irradiance;
  vec3 metal = e_metal * radiance;
  return mix(dielectric, metal, metallic) + m.emissive.rgb;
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
