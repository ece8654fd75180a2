#version 460
// Linear scene-referred RGBA (premultiplied) -> tone-mapped, sRGB-encoded RGBA8.
// A matte background (transparent, or a colour) is composited here, in display space, so that
// `background=#rrggbb` comes out as exactly that colour whatever the tone mapper.
#include "bindings.glsl"
#include "tonemap.glsl"

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(std430, binding = BINDING_LINEAR) readonly buffer Linear { vec4 linear_pixels[]; };
layout(std430, binding = BINDING_DISPLAY) writeonly buffer Display { uint display_pixels[]; };

const int TONEMAP_PBR_NEUTRAL = 0;
const int TONEMAP_ACES = 1;
const int TONEMAP_NONE = 2;
const int MATTE_NONE = 0;
const int MATTE_TRANSPARENT = 1;
const int MATTE_COLOR = 2;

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
  vec4 p = linear_pixels[i];
  float alpha = pc.matte == MATTE_NONE ? 1.0 : safe_clamp(p.a, 1.0);
  // Unpremultiply, and make NaN, negative and infinite radiance finite before any arithmetic.
  vec3 c = alpha > 0.0 ? p.rgb / alpha : vec3(0.0);
  c = vec3(safe_clamp(c.r, 1e15), safe_clamp(c.g, 1e15), safe_clamp(c.b, 1e15));
  vec3 t = pc.tonemap == TONEMAP_PBR_NEUTRAL ? tonemap_pbr_neutral(c)
         : pc.tonemap == TONEMAP_ACES        ? tonemap_aces(c)
                                             : clamp(c, 0.0, 1.0);
  float out_alpha = alpha;
  if (pc.matte == MATTE_COLOR) {
    t = t * alpha + pc.matte_color.rgb * (1.0 - alpha);
    out_alpha = 1.0;
  } else if (pc.matte == MATTE_NONE) {
    out_alpha = 1.0;
  }
  uint r = quantize8(srgb_encode(safe_clamp(t.r, 1.0)));
  uint g = quantize8(srgb_encode(safe_clamp(t.g, 1.0)));
  uint b = quantize8(srgb_encode(safe_clamp(t.b, 1.0)));
  uint a = quantize8(out_alpha);
  display_pixels[i] = r | (g << 8) | (b << 16) | (a << 24);
}
