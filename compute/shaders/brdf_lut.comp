#version 460
// The GGX lookup table of the split-sum integration, one texel per (mu = N.V, roughness) grid
// point: x = i / (n-1) -> mu (mu = 0 is evaluated at 1e-4), y = j / (n-1) -> roughness, n =
// LUT_SIZE.
//   A  = mean over visible-normal samples of (1 - s) G2/G1    } directional albedo of the lobe:
//   B  = mean of s G2/G1, s = (1 - V.H)^5                      } E(mu) = f0 A + f90 B
//   Dd = (1/pi) Int s cos(theta_l) dl: the Schlick weight averaged over a cosine lobe, so that
//        the literal glTF diffuse weight 1 - F(V.H) integrates to 1 - f0 (1 - Dd) - f90 Dd.
#include "bindings.glsl"
#include "sampling.glsl"
#include "brdf.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_LUT) writeonly buffer Lut { vec4 lut[]; };
layout(constant_id = SPEC_LUT_SIZE) const int LUT_SIZE = 2;  // set by the host
layout(push_constant) uniform Push {
  uint samples;  // <= 65535: lavapipe silently stops longer loops
} pc;

void main() {
  ivec2 id = ivec2(gl_GlobalInvocationID.xy);
  if (id.x >= LUT_SIZE || id.y >= LUT_SIZE) return;
  float mu = max(float(id.x) / float(LUT_SIZE - 1), 1e-4);
  float roughness = float(id.y) / float(LUT_SIZE - 1);
  float alpha = roughness * roughness;
  vec3 v = vec3(sqrt(max(1.0 - mu * mu, 0.0)), 0.0, mu);
  float a = 0.0, b = 0.0, dd = 0.0;
  for (uint i = 0u; i < pc.samples; ++i) {
    vec2 u = hammersley(i, pc.samples);
    vec3 h = sample_ggx_vndf(v, alpha, u);
    float v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    vec3 l = 2.0 * v_dot_h * h - v;
    if (l.z > 0.0) {
      float w = smith_g2_over_g1(mu, l.z, alpha);
      float s = schlick_weight(v_dot_h);
      a += (1.0 - s) * w;
      b += s * w;
    }
    vec3 lc = sample_cosine(u);
    dd += schlick_weight(dot(v, normalize(v + lc)));
  }
  lut[id.y * LUT_SIZE + id.x] = vec4(a, b, dd, 0.0) / float(pc.samples);
}
