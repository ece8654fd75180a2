#version 460
// Builds one level of a prefiltered environment from the source mip chain.
//  mode 0, specular: GGX-weighted radiance around direction N with V = N = R (the split-sum
//          assumption), importance sampled, source level chosen per sample by the sample's solid
//          angle (filtered importance sampling, Krivanek & Colbert 2008, no level bias). With
//          V = N a sample is the same in the texel's tangent frame for every texel, so the host
//          computes the level's samples once (compute/environment.cpp, prefilter_sample_table):
//          each sample's reflected direction in that frame and its source level (one, dithered
//          between the two around its footprint), grouped by level; a texel turns each into its
//          frame and reads one bilinear lookup there.
//  mode 1, irradiance: cosine-weighted mean radiance (E / pi) by brute force over a small source
//          level. Each source texel brings n.V per channel, V its radiance-weighted vector solid
//          angle over the level-0 texels inside it (the host's irradiance_moments, after the
//          info texel: (V_r, A.x), (V_g, A.y), (V_b, A.z)), clamped at 0; normalised by the same
//          sum of n.A, A its plain vector solid angle, so that a uniform map is exact. Exact for
//          the texels above n's horizon, wherever a sun lies inside them. No spherical
//          harmonics: a tiny bright sun cannot ring into negative values.
//  mode 2, a rough specular level: mode 0's lobe by brute force over a small source level:
//          each texel, at its centre, weighted by what the lobe gives it at V = N, D(h) G1(L) / 4
//          (F left to the albedo), times its solid angle. Importance samples of so wide a lobe read
//          coarse source levels at a few hundred fixed directions per texel, and a small bright
//          sun fell between them (qwantani); and mode 0's N.L weight, narrower than G1(L), made
//          such a lobe too dark where the map is brighter toward the horizon (docs/quality.md).
#include "bindings.glsl"
#include "sampling.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_PREFILTER_SOURCE) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std430, binding = BINDING_ENV_TEXELS) writeonly buffer Target { vec4 target_texels[]; };
// The source's levels and this level's samples, as floats (exact: every count and index is
// below 2^24): texels 0-15 the level records (first texel, width, height, 0), level 0 full
// resolution; texel 16 (level count, sample group count, 1 / the samples' summed weight, 0);
// then one texel per group (source level, first sample texel, end, 0), then the samples (x, y,
// z = the reflected direction in the tangent frame, z = N.L its weight; 0). Every invocation
// reads the same texel at the same time. A texel buffer, not a storage buffer:
// docs/performance.md.
layout(binding = BINDING_PREFILTER_SOURCE_LAYOUT) uniform samplerBuffer source_layout;
ivec4 source_level(int i) { return ivec4(texelFetch(source_layout, i)); }
layout(push_constant) uniform Push {
  ivec4 target;      // (first texel, width, height, mode)
  int source;        // the source level of modes 1 and 2
  float alpha;       // mode 2: the level's GGX alpha
  int pad[2];
} pc;

#include "equirect.glsl"

vec3 prefilter_specular(vec3 n) {
  vec3 t, b;
  orthonormal_basis(n, t, b);
  vec4 info = texelFetch(source_layout, 16);
  int groups = int(info.y);
  vec3 sum = vec3(0.0);
  for (int g = 0; g < groups; ++g) {
    ivec4 group = ivec4(texelFetch(source_layout, 17 + g));
    ivec4 level = source_level(group.x);
    for (int i = group.y; i < group.z; ++i) {
      vec4 s = texelFetch(source_layout, i);
      sum += env_bilinear(level, t * s.x + b * s.y + n * s.z) * s.z;
    }
  }
  return groups > 0 ? sum * info.z : env_bilinear(source_level(0), n);
}

const int FIRST_MOMENT = 17;  // mode 1: after the 16 level records and the info texel

vec3 prefilter_irradiance(vec3 n) {
  ivec4 src = source_level(pc.source);
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (int i = 0; i < src.y * src.z; ++i) {
    vec4 r = texelFetch(source_layout, FIRST_MOMENT + 3 * i);
    vec4 g = texelFetch(source_layout, FIRST_MOMENT + 3 * i + 1);
    vec4 b = texelFetch(source_layout, FIRST_MOMENT + 3 * i + 2);
    sum += max(vec3(dot(n, r.xyz), dot(n, g.xyz), dot(n, b.xyz)), vec3(0.0));
    weight += max(dot(n, vec3(r.w, g.w, b.w)), 0.0);
  }
  // Normalising by the summed weight (not by pi) makes a uniform environment exact.
  return weight > 0.0 ? sum / weight : vec3(0.0);
}

vec3 prefilter_specular_exact(vec3 n) {
  ivec4 src = source_level(pc.source);
  float a2 = pc.alpha * pc.alpha;
  vec3 sum = vec3(0.0);
  float weight = 0.0;
  for (int y = 0; y < src.z; ++y) {
    float theta0 = PI * float(y) / float(src.z);
    float theta1 = PI * float(y + 1) / float(src.z);
    float solid_angle = (TWO_PI / float(src.y)) * (cos(theta0) - cos(theta1));
    for (int x = 0; x < src.y; ++x) {
      vec3 l = equirect_to_direction(vec2((float(x) + 0.5) / float(src.y),
                                          (float(y) + 0.5) / float(src.z)));
      float nl = dot(n, l);
      if (nl <= 0.0) continue;
      // V = N: N.H^2 = (1 + N.L) / 2.
      float d = 0.5 * (1.0 + nl) * (a2 - 1.0) + 1.0;
      float g1 = 2.0 * nl / (nl + sqrt(a2 + (1.0 - a2) * nl * nl));
      float w = a2 / (d * d) * g1 * solid_angle;  // D G1 / 4 dOmega, without the constant 1 / (4 pi)
      sum += env_texel(src, x, y) * w;
      weight += w;
    }
  }
  return weight > 0.0 ? sum / weight : vec3(0.0);
}

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= pc.target.y || id.y >= pc.target.z) return;
  vec3 n = equirect_to_direction(vec2((float(id.x) + 0.5) / float(pc.target.y),
                                      (float(id.y) + 0.5) / float(pc.target.z)));
  vec3 c = pc.target.w == 0   ? prefilter_specular(n)
          : pc.target.w == 1 ? prefilter_irradiance(n)
                             : prefilter_specular_exact(n);
  target_texels[pc.target.x + id.y * pc.target.y + id.x] = vec4(c, 1.0);
}
