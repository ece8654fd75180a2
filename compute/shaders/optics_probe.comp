#version 460
// A test kernel for transmission.glsl's optics (tests/compute/optics_test.cpp): each invocation
// evaluates one query (cos_i, eta) and writes one vec4:
//   x = fresnel_dielectric(cos_i, eta)
//   y = 1 if refract_dir found a refracted ray (no total internal reflection), else 0
//   z = sin(theta_t) * eta / sin(theta_i) of that ray (Snell: 1), w = its cos(theta_t)
// Not used by the renderer. Buffers: queries (vec2), results; push: query count.
#include "bindings.glsl"
#include "common.glsl"
#include "sampling.glsl"
#include "random.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_PROBE_QUERIES) readonly buffer Queries { vec2 queries[]; };
layout(std430, binding = BINDING_PROBE_RESULTS) writeonly buffer Results { vec4 results[]; };
layout(push_constant) uniform Push { int count; } pc;

vec3 scene_radiance(vec3 o, vec3 d) { return vec3(0.0); }
#include "transmission.glsl"

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= pc.count) return;
  float cos_i = queries[i].x, eta = queries[i].y;  // eta = n_t / n_i
  float sin_i = sqrt(max(1.0 - cos_i * cos_i, 0.0));
  vec3 n = vec3(0.0, 0.0, 1.0);
  vec3 d = vec3(sin_i, 0.0, -cos_i);  // arriving at the interface, against n
  vec3 t;
  bool ok = refract_dir(d, n, 1.0 / eta, t);
  float sin_t = ok ? length(t.xy) : 0.0;
  results[i] = vec4(fresnel_dielectric(cos_i, eta), ok ? 1.0 : 0.0,
                    ok && sin_i > 0.0 ? sin_t * eta / sin_i : 1.0, ok ? -t.z : 0.0);
}
