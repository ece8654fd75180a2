#version 460
// What the environment gives a plain split-sum swatch (aa 1) of one size, per pixel: the
// irradiance at the normal of the pixel's covered shading point (coverage.glsl) and each
// prefiltered level's radiance along its reflection (level 0 over the pixel's footprint; the
// smoother levels at grazing view scaled to the lobe the view sees, view_lobe_ratio). These
// depend on the size, the map and its turn only, so swatch.comp's ENV_TABLE variants (materials
// that do not perturb the normal) read them here instead of repeating the same equirect lookups
// for every swatch, with the same values: the lookups are environment.glsl's, at the same
// directions (except the mirror entry and the view's lobe, which only the table can afford).
// Pixel i's entries are env_table[i * (levels + 1) + k]: k = 0 the irradiance, k = 1 + l level l
// (its .a: the f90 part's share of the lobe, view_lobe_ratio; 1 outside the view's lobe).
// Pixels the sphere does not cover are 0.
#include "bindings.glsl"
#include "common.glsl"
#include "coverage.glsl"
#include "sampling.glsl"
#include "brdf.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_ENV_TEXELS) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std140, binding = BINDING_ENV_LAYOUT) uniform EnvLayoutBlock { EnvLayout env_layout; };  // see bindings.glsl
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

// The view's lobe. The levels are prefiltered at v = n, where the GGX lobe is round about R. At
// grazing view it is not: narrower across the plane of incidence (by about n.v), cut by the
// horizon, and weighted by the visible normals. Where n.v < VIEW_LOBE_FULL (blended up to
// VIEW_LOBE_START) each level of roughness <= VIEW_LOBE_MAX_ROUGHNESS is scaled by the ratio of
// the lobe at the pixel's view to the lobe at v = n around R, both estimated from the same
// VIEW_LOBE_SAMPLES points of the box-filtered level 0 (their quadrature errors cancel in the
// ratio). Measured (docs/quality.md, "The preview rung's lookups"): gold r0.3 5.25 -> 3.7 under
// studio, 13.5 -> 8.9 under the warehouse (with the f90 part, swatch.comp).
const int VIEW_LOBE_SAMPLES = 16;
const float VIEW_LOBE_MAX_ROUGHNESS = 0.45;
const float VIEW_LOBE_START = 0.85, VIEW_LOBE_FULL = 0.7;
const float VIEW_LOBE_MAX_RATIO = 8.0;

// lobe(v) / lobe(v = n) for GGX `alpha` at normal n, per channel; and `f90`, the luminance of
// the lobe at v weighted by Schlick's (1 - v.h)^5 over its plain luminance: the f90 part of the
// split sum's albedo f0 A + f90 B sees the lobe's grazing side more (swatch.comp scales B by it).
vec3 view_lobe_ratio(vec3 n, vec3 v, float alpha, out float f90) {
  f90 = 1.0;
  vec3 sum_s = vec3(0.0);
  float w_s = 0.0;
  float a2 = alpha * alpha;
  float mu = max(dot(v, n), 1e-4);
  vec3 vt = v - dot(v, n) * n;
  float lt = length(vt);
  if (lt < 1e-6) return vec3(1.0);
  // Frame (e1, e2, n), e1 toward R's side of the plane of incidence; the v = n frame is the same
  // turned by the angle between n and R, so that the same point falls on the same side of both
  // lobes.
  vec3 e1 = -vt / lt, e2 = cross(n, e1);
  float st = sqrt(max(1.0 - mu * mu, 0.0));
  vec3 vl = vec3(-st, 0.0, mu);
  vec3 e1r = mu * e1 - st * n, nr = mu * n + st * e1;
  float av = sqrt(mu * mu + a2 * (1.0 - mu * mu));
  vec3 sum_v = vec3(0.0), sum_n = vec3(0.0);
  float w_v = 0.0, w_n = 0.0;
  const float k = float(VIEW_LOBE_SAMPLES);
  for (int i = 0; i < VIEW_LOBE_SAMPLES; ++i) {
    vec2 u = fract(hammersley(uint(i), uint(VIEW_LOBE_SAMPLES)) + vec2(0.5 / k));
    // At the view: visible-normal samples, weight G2 / G1 (smith_g2_over_g1 in brdf.glsl).
    vec3 h = sample_ggx_vndf(vl, alpha, u);
    vec3 l = reflect(-vl, h);
    if (l.z > 0.0) {
      float d = h.z * h.z * (a2 - 1.0) + 1.0;
      float pdf = a2 / (PI * d * d) / (2.0 * (mu + av));
      float al = sqrt(l.z * l.z + a2 * (1.0 - l.z * l.z));
      float w = l.z * (mu + av) / (l.z * av + mu * al);
      vec2 uv = env_uv(e1 * l.x + e2 * l.y + n * l.z);
      vec3 c = env_box_uv(uv, env_box_lod(uv, 1.0 / (k * pdf), 0.0));
      sum_v += w * c;
      w_v += w;
      float s = schlick_weight(dot(vl, h));
      sum_s += w * s * c;
      w_s += w * s;
    }
    // At v = n = R, as the prefilter weights it (prefilter.comp: D sampled, weight n.l).
    vec3 hn = sample_ggx_vndf(vec3(0.0, 0.0, 1.0), alpha, u);
    vec3 ln = vec3(2.0 * hn.z * hn.x, 2.0 * hn.z * hn.y, 2.0 * hn.z * hn.z - 1.0);
    if (ln.z > 0.0) {
      float d = hn.z * hn.z * (a2 - 1.0) + 1.0;
      float pdf = a2 / (PI * d * d) * 0.25;
      vec2 uv = env_uv(e1r * ln.x + e2 * ln.y + nr * ln.z);
      sum_n += ln.z * env_box_uv(uv, env_box_lod(uv, 1.0 / (k * pdf), 0.0));
      w_n += ln.z;
    }
  }
  if (w_v <= 0.0 || w_n <= 0.0) return vec3(1.0);
  vec3 lobe_v = sum_v / w_v, lobe_n = sum_n / w_n;
  const vec3 luminance = vec3(0.2126, 0.7152, 0.0722);
  if (w_s > 0.0)
    f90 = clamp((dot(sum_s, luminance) / w_s + 1e-20) / (dot(lobe_v, luminance) + 1e-20), 0.0,
                VIEW_LOBE_MAX_RATIO);
  // A channel both lobes see as black keeps its level; never more than VIEW_LOBE_MAX_RATIO.
  vec3 eps = vec3(1e-4 * (max3(lobe_v) + max3(lobe_n)) + 1e-20);
  return min((lobe_v + eps) / (lobe_n + eps), vec3(VIEW_LOBE_MAX_RATIO));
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
  env_table[base + 1] = vec4(pixel_mirror(id.xy, fsize, width, env_mirror_footprint(uv, width)), 1.0);
  vec3 r = reflect(-v, n);
  float view = clamp((VIEW_LOBE_START - dot(n, v)) / (VIEW_LOBE_START - VIEW_LOBE_FULL), 0.0, 1.0);
  for (int l = 1; l < levels; ++l) {
    vec3 level = env_bilinear_uv(env_layout.spec[l], env_uv(env_level_dir(r, n, l, levels)));
    float rl = float(l) / float(levels - 1);
    float f90 = 1.0;
    if (view > 0.0 && rl <= VIEW_LOBE_MAX_ROUGHNESS) {
      level *= mix(vec3(1.0), view_lobe_ratio(n, v, rl * rl, f90), view);
      f90 = mix(1.0, f90, view);
    }
    env_table[base + 1 + l] = vec4(level, f90);
  }
}
