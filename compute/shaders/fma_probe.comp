#version 460
// Benchmarks only (tests/bench/bench_swatches.cpp): the device's fused multiply-add rate, the
// roof of docs/performance.md's roofline. Each invocation runs 8 independent vec4 FMA chains of
// `iterations` steps (2 FLOPs per component per step) and writes one sum, so nothing is dead.
#include "bindings.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_PROBE_RESULTS) writeonly buffer Results { vec4 results[]; };
layout(push_constant) uniform Push {
  int iterations;
  float seed;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  vec4 a = vec4(pc.seed + float(i & 7u) * 1e-3);
  vec4 m = vec4(0.999, 0.998, 0.997, 0.996), c = vec4(1e-3);
  vec4 x0 = a, x1 = a + 1.0, x2 = a + 2.0, x3 = a + 3.0;
  vec4 x4 = a + 4.0, x5 = a + 5.0, x6 = a + 6.0, x7 = a + 7.0;
  for (int k = 0; k < pc.iterations; ++k) {
    x0 = fma(x0, m, c); x1 = fma(x1, m, c); x2 = fma(x2, m, c); x3 = fma(x3, m, c);
    x4 = fma(x4, m, c); x5 = fma(x5, m, c); x6 = fma(x6, m, c); x7 = fma(x7, m, c);
  }
  results[i] = x0 + x1 + x2 + x3 + x4 + x5 + x6 + x7;
}
