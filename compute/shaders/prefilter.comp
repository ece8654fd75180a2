#version 460
// Builds one level of a prefiltered environment from the source mip chain.
//  mode 0, specular: GGX-weighted radiance around direction N with V = N = R (the split-sum
//          assumption), importance sampled, source level chosen per sample by the sample's solid
//          angle (filtered importance sampling, Krivanek & Colbert 2008).
//  mode 1, irradiance: cosine-weighted mean radiance (E / pi) by brute force over a small source
//          level, weighted by each texel's exact solid angle. No spherical harmonics: a tiny bright
//          sun cannot ring into negative values.
#include "bindings.glsl"
#include "sampling.glsl"
#include "brdf.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_PREFILTER_SOURCE) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std430, binding = BINDING_ENV_TEXELS) writeonly buffer Target { vec4 target_texels[]; };
// The source's levels: 16 records (first texel, width, height, 0) as floats (exact: every
// count is below 2^24), level 0 full resolution, then one whose x is the number of levels. A
// texel buffer, not a storage buffer: an index that differs between lanes (each sample's level)
// is one gather there, and one load per lane from a storage buffer (docs/performance.md).
layout(binding = BINDING_PREFILTER_SOURCE_LAYOUT) uniform samplerBuffer source_layout;
ivec4 source_level(int i) { return ivec4(texelFetch(source_layout, i)); }
int source_level_count() { return int(texelFetch(source_layout, 16).x); }
layout(push_constant) uniform Push {
  ivec4 target;      // (first texel, width, height, mode)
  float roughness;
  uint samples;      // <= 4096
  int irradiance_source;  // source level used by mode 1
  int pad;
} pc;

#include "equirect.glsl"

// The source read at a fractional level, between two of its `count` levels.
vec3 source_lod(vec3 dir, float lod, int count) {
  float l = clamp(lod, 0.0, float(count - 1));
  int i0 = int(floor(l));
  int i1 = min(i0 + 1, count - 1);
  vec3 a = env_bilinear(source_level(i0), dir);
  return i1 == i0 ? a : mix(a, env_bilinear(source_level(i1), dir), l - float(i0));
}

vec3 prefilter_specular(vec3 n) {
  float alpha = pc.roughness * pc.roughness;
  vec3 t, b;
  orthonormal_basis(n, t, b);
  ivec4 s0 = source_level(0);
  int count = source_level_count();
  float texel_solid_angle = 4.0 * PI / float(s0.y * s0.z);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (uint i = 0u; i < pc.samples; ++i) {
    vec3 ht = sample_ggx_vndf(vec3(0.0, 0.0, 1.0), alpha, hammersley(i, pc.samples));
    vec3 h = t * ht.x + b * ht.y + n * ht.z;
    vec3 l = 2.0 * dot(n, h) * h - n;
    float n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) continue;
    float pdf = ggx_d(ht.z, alpha) * 0.25;  // D(h) n.h / (4 v.h) with v = n
    float sample_solid_angle = 1.0 / (float(pc.samples) * pdf + 1e-20);
    float lod = 0.5 * log2(sample_solid_angle / texel_solid_angle) + 1.0;
    sum += source_lod(l, lod, count) * n_dot_l;
    weight += n_dot_l;
  }
  return weight > 0.0 ? sum / weight : source_lod(n, 0.0, count);
}

vec3 prefilter_irradiance(vec3 n) {
  ivec4 src = source_level(pc.irradiance_source);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (int y = 0; y < src.z; ++y) {
    float theta0 = PI * float(y) / float(src.z);
    float theta1 = PI * float(y + 1) / float(src.z);
    float solid_angle = (TWO_PI / float(src.y)) * (cos(theta0) - cos(theta1));
    for (int x = 0; x < src.y; ++x) {
      vec3 dir = equirect_to_direction(vec2((float(x) + 0.5) / float(src.y),
                                            (float(y) + 0.5) / float(src.z)));
      float w = max(dot(n, dir), 0.0) * solid_angle;
      sum += env_texel(src, x, y) * w;
      weight += w;
    }
  }
  // Normalising by the summed weight (not by pi) makes a uniform environment exact.
  return weight > 0.0 ? sum / weight : vec3(0.0);
}

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= pc.target.y || id.y >= pc.target.z) return;
  vec3 n = equirect_to_direction(vec2((float(id.x) + 0.5) / float(pc.target.y),
                                      (float(id.y) + 0.5) / float(pc.target.z)));
  vec3 c = pc.target.w == 0 ? prefilter_specular(n) : prefilter_irradiance(n);
  target_texels[pc.target.x + id.y * pc.target.y + id.x] = vec4(c, 1.0);
}
