#version 460
// Linear scene-referred RGBA (premultiplied) -> tone-mapped, sRGB-encoded RGBA8 (display_pixel,
// tonemap.glsl): the display pass of the Monte Carlo integrator and of renders that also return
// the linear images. Split-sum renders that want only display pixels write them in swatch.comp.
#include "bindings.glsl"
#include "tonemap.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_LINEAR) readonly buffer Linear { vec4 linear_pixels[]; };
layout(std430, binding = BINDING_DISPLAY) writeonly buffer Display { uint display_pixels[]; };

layout(push_constant) uniform Push {
  vec4 matte_color;  // linear display colour (sRGB-decoded #rrggbb)
  uint count;        // pixels in this dispatch
  uint row_pitch;    // invocations per row of the 2D dispatch
  int tonemap;
  int matte;
} pc;

void main() {
  uint i = gl_GlobalInvocationID.y * pc.row_pitch + gl_GlobalInvocationID.x;
  if (i >= pc.count) return;
  display_pixels[i] = display_pixel(linear_pixels[i], pc.tonemap, pc.matte, pc.matte_color.rgb);
}
