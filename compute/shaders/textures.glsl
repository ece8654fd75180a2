// Material textures on the analytic unit sphere: its UV parameterisation and tangent frame, the
// pixel footprint in UV, and glTF texture sampling (KHR_texture_transform, sampler filters and
// wraps, mip selection, sRGB decoding) from the buffers built by compute/textures.cpp.
//
// Include order in a kernel (texture_types.glsl declares the structs the buffers need):
//
//   #define TEXTURE_SLOT_COUNT 17                 // api::kTextureSlotCount (checked below)
//   #include "texture_types.glsl"
//   layout(std430, binding = BINDING_TEXTURE_TABLE) readonly buffer TextureTable  { GpuTexture textures[]; };
//   layout(std430, binding = BINDING_TEXELS) readonly buffer Texels        { uint texels[]; };
//   layout(std430, binding = BINDING_MATERIAL_SLOTS) readonly buffer MaterialSlots { GpuTextureSlot material_slots[]; };
//   #include "textures.glsl"
//
// The sphere's UV (sphere_uv): for the unit normal n = (x, y, z),
//   u = 0.5 + atan(x, z) / (2 pi)     u = 0.5 faces the camera (+Z); u grows to the east, i.e.
//                                      towards +X at the front; the seam u = 0 = 1 is at the back
//   v = acos(y) / pi                  v = 0 at the north pole +Y, v = 1 at -Y (glTF's UV origin is
//                                      the image's top-left corner, so the image's top row is north)
// One UV set: every TEXCOORD_n (and KHR_texture_transform's texCoord override) is this one.
// The tangent frame (sphere_tangent_frame): t = dP/du normalised (east), b = cross(n, t) (north,
// towards decreasing v): glTF's normal-map convention (+X right, +Y up in the image) with
// tangent.w = +1. Normal maps are not rotated with KHR_texture_transform (as the sample renderer).
//
// Level of detail: sample_slot takes the pixel footprint in UV units (sphere_uv_footprint),
// multiplies it by the transform's largest stretch (the longer column of its 2x2 part) and by
// max(width, height) of level 0: rho texels; lambda = log2(rho). lambda <= 0 magnifies
// (mag_filter, level 0); otherwise min_filter: NEAREST / LINEAR use level 0 only; *_MIPMAP_NEAREST
// the level nearest to lambda (ceil(lambda + 0.5) - 1, as OpenGL); *_MIPMAP_LINEAR blends
// floor(lambda) and the next level; lambda is clamped to [0, levels - 1]. Isotropic (no
// anisotropic filtering): the footprint is the longer axis of the pixel's ellipse.
//
// Colour slots (TEXTURE_SRGB_SLOT_MASK: baseColor, emissive, specularColor, sheenColor) are
// decoded from sRGB per texel, before filtering (exact piecewise curve), like an sRGB image
// format; alpha and every other slot are linear. The result is the texel value in [0, 1]; an
// unbound slot returns vec4(1.0) (the neutral multiplier: factors alone apply), so check
// slot_bound() before a normal map (sample_normal_slot does).
//
// Robustness: any uv (NaN -> 0, +-Inf and huge values clamped to +-1e6 before wrapping), any
// footprint (NaN -> 0), any texture/slot index (out of range -> unbound) give finite results;
// texel reads are clamped into the buffer. There is no loop anywhere in this file (llvmpipe
// counts nested iterations against the outermost loop's 65535 cap).
#ifndef SWATCHD_TEXTURES_GLSL
#define SWATCHD_TEXTURES_GLSL
#include "common.glsl"
#include "texture_types.glsl"

#ifndef TEXTURE_SLOT_COUNT
#define TEXTURE_SLOT_COUNT 17
#endif
#if TEXTURE_SLOT_COUNT != 17
#error "TEXTURE_SLOT_COUNT must be 17 (api::kTextureSlotCount)"
#endif

const int TEXTURE_MAX_LEVELS = 15;      // compute::kTextureMaxLevels
const float TEXTURE_UV_LIMIT = 1.0e6;   // |uv| is clamped to this before wrapping

// ---- the sphere -------------------------------------------------------------------------------

vec2 sphere_uv(vec3 n) {
  // atan(0, 0) is undefined: the poles take u = 0.5.
  float u = (abs(n.x) + abs(n.z)) > 0.0 ? 0.5 + atan(n.x, n.z) * (1.0 / TWO_PI) : 0.5;
  // v = acos(y) / pi, as atan(sin, cos): lavapipe's acos is off by up to ~1.5e-4 rad, its
  // two-argument atan is ~100x closer (and this needs no clamp).
  float s = length(n.xz);
  float v = (s > 0.0 || n.y != 0.0) ? atan(s, n.y) * INV_PI : 0.5;
  return vec2(u, v);
}

void sphere_tangent_frame(vec3 n, out vec3 t, out vec3 b) {
  vec3 east = vec3(n.z, 0.0, -n.x);  // dP/du / (2 pi), length sin(theta)
  float s = length(east);
  if (s > 1e-6) {
    t = east / s;
  } else {  // at a pole: any tangent orthogonal to n
    vec3 e = vec3(1.0, 0.0, 0.0) - n * n.x;
    float l = length(e);
    t = l > 1e-6 ? e / l : vec3(0.0, 0.0, 1.0);
  }
  b = cross(n, t);
}

// world_footprint: the pixel's width at the hit point, perpendicular to the ray (for the swatch
// camera: hit distance * 2 * TAN_HALF_FOV / size). Returns the longer axis of the footprint in
// UV units: the pixel is stretched by 1 / N.V along the view-tilted tangent direction, and UV
// changes by 1 / (2 pi sin(theta)) per unit length eastwards, 1 / pi northwards.
float sphere_uv_footprint(vec3 n, vec3 v, float world_footprint) {
  vec3 t, b;
  sphere_tangent_frame(n, t, b);
  float s = max(length(vec2(n.x, n.z)), 1e-4);  // sin(theta)
  float du = 1.0 / (TWO_PI * s);
  float dv = INV_PI;
  float nv = max(dot(n, v), 1e-3);
  vec3 vt = v - n * dot(n, v);
  float lt = length(vt);
  vec3 a = lt > 1e-6 ? vt / lt : t;  // the tilted axis (any, when looking straight on)
  vec3 c = cross(n, a);
  float ua = length(vec2(dot(a, t) * du, dot(a, b) * dv));
  float uc = length(vec2(dot(c, t) * du, dot(c, b) * dv));
  return safe_clamp(world_footprint * max(ua / nv, uc), 1.0e4);
}

// ---- sampling ---------------------------------------------------------------------------------

vec2 texture_sanitize_uv(vec2 uv) {
  uv = mix(uv, vec2(0.0), isnan(uv));
  return clamp(uv, vec2(-TEXTURE_UV_LIMIT), vec2(TEXTURE_UV_LIMIT));
}

vec3 texture_srgb_to_linear(vec3 c) {
  vec3 lo = c * (1.0 / 12.92);
  vec3 hi = pow((c + 0.055) * (1.0 / 1.055), vec3(2.4));
  return mix(hi, lo, lessThanEqual(c, vec3(0.04045)));
}

// First texel of `level`, relative to first_texel: the sizes of the levels before it, written
// out (no loop).
int texture_level_offset(int w, int h, int level) {
  int off = 0;
#define SWATCHD_TEXTURE_LEVEL(j) if (level > j) off += max(w >> j, 1) * max(h >> j, 1);
  SWATCHD_TEXTURE_LEVEL(0) SWATCHD_TEXTURE_LEVEL(1) SWATCHD_TEXTURE_LEVEL(2)
  SWATCHD_TEXTURE_LEVEL(3) SWATCHD_TEXTURE_LEVEL(4) SWATCHD_TEXTURE_LEVEL(5)
  SWATCHD_TEXTURE_LEVEL(6) SWATCHD_TEXTURE_LEVEL(7) SWATCHD_TEXTURE_LEVEL(8)
  SWATCHD_TEXTURE_LEVEL(9) SWATCHD_TEXTURE_LEVEL(10) SWATCHD_TEXTURE_LEVEL(11)
  SWATCHD_TEXTURE_LEVEL(12) SWATCHD_TEXTURE_LEVEL(13)
#undef SWATCHD_TEXTURE_LEVEL
  return off;
}

// u reduced to a small range per wrap mode (texture_wrap_index finishes the job on texels).
float texture_reduce(float u, int mode) {
  if (mode == SAMPLER_CLAMP_TO_EDGE) return clamp(u, -1.0, 2.0);
  if (mode == SAMPLER_MIRRORED_REPEAT) return u - 2.0 * floor(u * 0.5);  // [0, 2]
  return fract(u);                                                       // [0, 1]
}

// i is within [-2n, 3n] after texture_reduce; GLSL's % is undefined for negative operands.
int texture_wrap_index(int i, int n, int mode) {
  if (mode == SAMPLER_CLAMP_TO_EDGE) return clamp(i, 0, n - 1);
  if (mode == SAMPLER_MIRRORED_REPEAT) {
    int m = (clamp(i, -2 * n, 4 * n) + 4 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
  }
  return (clamp(i, -2 * n, 4 * n) + 2 * n) % n;
}

vec4 texture_fetch(int base, int w, int x, int y, bool srgb) {
  int idx = clamp(base + y * w + x, 0, int(texels.length()) - 1);
  vec4 c = unpackUnorm4x8(texels[idx]);
  if (srgb) c.rgb = texture_srgb_to_linear(c.rgb);
  return c;
}

// One level, nearest or bilinear, with the texture's wraps; uv already sanitised.
vec4 texture_sample_level(GpuTexture tex, int level, vec2 uv, bool bilinear, bool srgb) {
  int w = max(tex.width >> level, 1), h = max(tex.height >> level, 1);
  int base = tex.first_texel + texture_level_offset(tex.width, tex.height, level);
  float u = texture_reduce(uv.x, tex.wrap_s) * float(w);
  float v = texture_reduce(uv.y, tex.wrap_t) * float(h);
  if (!bilinear) {
    int x = texture_wrap_index(int(floor(u)), w, tex.wrap_s);
    int y = texture_wrap_index(int(floor(v)), h, tex.wrap_t);
    return texture_fetch(base, w, x, y, srgb);
  }
  vec2 p = vec2(u, v) - 0.5;
  vec2 p0 = floor(p);
  vec2 f = p - p0;
  int x0 = texture_wrap_index(int(p0.x), w, tex.wrap_s);
  int x1 = texture_wrap_index(int(p0.x) + 1, w, tex.wrap_s);
  int y0 = texture_wrap_index(int(p0.y), h, tex.wrap_t);
  int y1 = texture_wrap_index(int(p0.y) + 1, h, tex.wrap_t);
  vec4 c00 = texture_fetch(base, w, x0, y0, srgb);
  vec4 c10 = texture_fetch(base, w, x1, y0, srgb);
  vec4 c01 = texture_fetch(base, w, x0, y1, srgb);
  vec4 c11 = texture_fetch(base, w, x1, y1, srgb);
  return mix(mix(c00, c10, f.x), mix(c01, c11, f.x), f.y);
}

bool texture_slot_in_range(uint job, int slot) {
  return slot >= 0 && slot < TEXTURE_SLOT_COUNT &&
         job * uint(TEXTURE_SLOT_COUNT) + uint(slot) < uint(material_slots.length());
}

// The GpuTexture index of a slot, -1 when unbound.
int slot_texture(uint job, int slot) {
  if (!texture_slot_in_range(job, slot)) return -1;
  float fi = material_slots[job * uint(TEXTURE_SLOT_COUNT) + uint(slot)].row1.w;
  if (!(fi >= 0.0) || fi >= float(textures.length())) return -1;
  return int(fi);
}

bool slot_bound(uint job, int slot) { return slot_texture(job, slot) >= 0; }

// normalTexture.scale / occlusionTexture.strength / clearcoatNormalTexture.scale; 1 otherwise.
float slot_scale(uint job, int slot) {
  if (!texture_slot_in_range(job, slot)) return 1.0;
  return material_slots[job * uint(TEXTURE_SLOT_COUNT) + uint(slot)].row0.w;
}

vec4 sample_slot(uint job, int slot, vec2 uv, float uv_footprint) {
  int ti = slot_texture(job, slot);
  if (ti < 0) return vec4(1.0);
  GpuTextureSlot s = material_slots[job * uint(TEXTURE_SLOT_COUNT) + uint(slot)];
  GpuTexture tex = textures[ti];
  if (tex.width < 1 || tex.height < 1 || tex.levels < 1) return vec4(1.0);
  bool srgb = ((TEXTURE_SRGB_SLOT_MASK >> slot) & 1) != 0;

  vec3 p = vec3(texture_sanitize_uv(uv), 1.0);
  vec2 st = texture_sanitize_uv(vec2(dot(s.row0.xyz, p), dot(s.row1.xyz, p)));

  float stretch = max(length(vec2(s.row0.x, s.row1.x)), length(vec2(s.row0.y, s.row1.y)));
  float rho = safe_clamp(uv_footprint, 1.0e4) * safe_clamp(stretch, 1.0e6) *
              float(max(tex.width, tex.height));
  float lambda = log2(max(rho, 1e-20));
  int levels = min(tex.levels, TEXTURE_MAX_LEVELS);
  float lod = clamp(lambda, 0.0, float(levels - 1));

  bool bilinear;
  int level_a = 0, level_b = 0;
  float blend = 0.0;
  if (lambda <= 0.0) {
    bilinear = tex.mag_filter != SAMPLER_NEAREST;
  } else {
    int mf = tex.min_filter;
    bilinear = !(mf == SAMPLER_NEAREST || mf == SAMPLER_NEAREST_MIPMAP_NEAREST ||
                 mf == SAMPLER_NEAREST_MIPMAP_LINEAR);
    if (mf == SAMPLER_NEAREST_MIPMAP_NEAREST || mf == SAMPLER_LINEAR_MIPMAP_NEAREST) {
      level_a = clamp(int(ceil(lod + 0.5)) - 1, 0, levels - 1);
      level_b = level_a;
    } else if (mf != SAMPLER_NEAREST && mf != SAMPLER_LINEAR) {  // *_MIPMAP_LINEAR
      level_a = int(floor(lod));
      level_b = min(level_a + 1, levels - 1);
      blend = lod - float(level_a);
    }
  }
  vec4 c = texture_sample_level(tex, level_a, st, bilinear, srgb);
  if (blend > 0.0 && level_b != level_a)
    c = mix(c, texture_sample_level(tex, level_b, st, bilinear, srgb), blend);
  return c;
}

// glTF normal map: tn = normalize((rgb * 2 - 1) * (scale, scale, 1)), to world with the sphere
// frame. A degenerate sample (or result) returns n.
vec3 perturb_normal(vec3 n, vec3 tangent_normal_sample_rgb, float scale) {
  vec3 tn = (tangent_normal_sample_rgb * 2.0 - 1.0) * vec3(scale, scale, 1.0);
  float l = length(tn);
  if (!(l > 1e-8)) return n;
  tn /= l;
  vec3 t, b;
  sphere_tangent_frame(n, t, b);
  vec3 w = t * tn.x + b * tn.y + n * tn.z;
  float lw = length(w);
  return lw > 1e-8 ? w / lw : n;
}

// The shading normal from a normal-map slot (TEXTURE_SLOT_NORMAL or _CLEARCOAT_NORMAL) with its
// scale; n itself when the slot is unbound.
vec3 sample_normal_slot(uint job, int slot, vec3 n, vec2 uv, float uv_footprint) {
  if (!slot_bound(job, slot)) return n;
  return perturb_normal(n, sample_slot(job, slot, uv, uv_footprint).rgb, slot_scale(job, slot));
}

#endif
