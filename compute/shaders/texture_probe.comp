#version 460
// A test kernel for textures.glsl (tests/compute/texture_sampling_test.cpp): each invocation
// evaluates one query and writes two vec4. Not used by the renderer.
//   mode 0: r0 = sample_slot(job, slot, a.xy, a.z)
//   mode 1: r0.xy = sphere_uv(a.xyz)
//   mode 2: sphere_tangent_frame(a.xyz, t, b): r0.xyz = t, r1.xyz = b
//   mode 3: r0.x = sphere_uv_footprint(a.xyz, b.xyz, b.w)
//   mode 4: r0.xyz = perturb_normal(a.xyz, b.xyz, b.w)
//   mode 5: r0.xyz = sample_normal_slot(job, slot, b.xyz, a.xy, a.z)
// Buffers: the three texture buffers, queries, results; push: query count.
#include "bindings.glsl"
#include "common.glsl"
#define TEXTURE_SLOT_COUNT 17
#include "texture_types.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_TEXTURE_TABLE) readonly buffer TextureTable { GpuTexture textures[]; };
layout(std430, binding = BINDING_TEXELS) readonly buffer Texels { uint texels[]; };
layout(std430, binding = BINDING_MATERIAL_SLOTS) readonly buffer MaterialSlots { GpuTextureSlot material_slots[]; };

struct ProbeQuery {
  vec4 a;
  vec4 b;
  ivec4 c;  // x mode, y job, z slot
};
layout(std430, binding = BINDING_PROBE_QUERIES) readonly buffer Queries { ProbeQuery queries[]; };
layout(std430, binding = BINDING_PROBE_RESULTS) writeonly buffer Results { vec4 results[]; };

layout(push_constant) uniform Push { int count; } pc;

#include "textures.glsl"

void main() {
  int i = int(gl_GlobalInvocationID.x);
  if (i >= pc.count) return;
  ProbeQuery q = queries[i];
  vec4 r0 = vec4(0.0), r1 = vec4(0.0);
  int mode = q.c.x;
  uint job = uint(q.c.y);
  int slot = q.c.z;
  if (mode == 0) {
    r0 = sample_slot(job, slot, q.a.xy, q.a.z);
  } else if (mode == 1) {
    r0.xy = sphere_uv(q.a.xyz);
  } else if (mode == 2) {
    vec3 t, b;
    sphere_tangent_frame(q.a.xyz, t, b);
    r0.xyz = t;
    r1.xyz = b;
  } else if (mode == 3) {
    r0.x = sphere_uv_footprint(q.a.xyz, q.b.xyz, q.b.w);
  } else if (mode == 4) {
    r0.xyz = perturb_normal(q.a.xyz, q.b.xyz, q.b.w);
  } else if (mode == 5) {
    r0.xyz = sample_normal_slot(job, slot, q.b.xyz, q.a.xy, q.a.z);
  }
  results[2 * i] = r0;
  results[2 * i + 1] = r1;
}
