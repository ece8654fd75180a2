#version 460
// Renders the swatches of a batch: z = swatch (job), each row of a workgroup a segment of pixels.
// Variant defines (the pipeline cache key): MODEL_PHYSICAL or MODEL_GLTF,
// LIGHTING_DRAFT (the cheaper lighting of the draft rung: see shade()), OUTPUT_DISPLAY (write
// tone-mapped RGBA8, tonemap.glsl, instead of linear pixels: no second pass), ENV_TABLE (read
// the environment at each pixel's shading point from env_table.comp's table instead of the
// map: for materials that do not perturb the normal, analytic coverage only), and the material's
// feature set (compute/features.cpp): FEATURE_TRANSMISSION, FEATURE_VOLUME, FEATURE_DISPERSION,
// FEATURE_CLEARCOAT, FEATURE_SHEEN, FEATURE_IRIDESCENCE, FEATURE_ANISOTROPY, TEXTURE_<slot>.
// Code for a feature the batch's materials lack is not compiled in.
//
// Transmission is traced through the ball (transmission.glsl): deterministic when smooth, and
// `transmission_samples` stratified paths per shading point when rough.
//
// Integration: split sum. Specular = prefiltered radiance(R, roughness) x E_spec(mu), with
// E_spec = f0 A + f90 B from the GGX lookup table; diffuse = irradiance/pi x baseColor x weight.
// The two layering models are defined in material.glsl.
#include "bindings.glsl"
#include "common.glsl"
#include "scene.glsl"
#include "coverage.glsl"
#include "sampling.glsl"
#include "random.glsl"

#if !defined(MODEL_PHYSICAL) && !defined(MODEL_GLTF)
#error "define MODEL_PHYSICAL or MODEL_GLTF"
#endif

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_MATERIALS) uniform samplerBuffer material_texels;  // material_fetch.glsl
#include "material_fetch.glsl"
#if defined(OUTPUT_DISPLAY)
#include "tonemap.glsl"
layout(std430, binding = BINDING_DISPLAY) writeonly buffer Display { uint display_pixels[]; };
#else
layout(std430, binding = BINDING_LINEAR) writeonly buffer Output { vec4 pixels[]; };
#endif
layout(binding = BINDING_ENV_TEXELS) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std140, binding = BINDING_ENV_LAYOUT) uniform EnvLayoutBlock { EnvLayout env_layout; };  // see bindings.glsl
layout(binding = BINDING_LUT) uniform samplerBuffer lut_texels;  // texels: see material.glsl
layout(std430, binding = BINDING_SHEEN_LUT) readonly buffer SheenLut { float sheen_lut[]; };
layout(constant_id = SPEC_LUT_SIZE) const int LUT_SIZE = 2;              // set by the host
layout(constant_id = SPEC_SHEEN_LUT_SIZE) const int SHEEN_LUT_SIZE = 2;  // set by the host
// The backdrop, tone mapper and matte, set by the host (bindings.glsl: constants, so that the
// code of the others is not compiled in).
layout(constant_id = SPEC_BACKGROUND) const int BACKGROUND = 0;
layout(constant_id = SPEC_TONEMAP) const int TONEMAP = 0;
layout(constant_id = SPEC_MATTE) const int MATTE = 0;
// The supersampling grid (1: analytic coverage; n >= 2: silhouette pixels take n^2 samples,
// n <= 8), a constant so that the path not taken is not compiled in (both would run, masked).
layout(constant_id = SPEC_AA_GRID) const int AA_GRID = 1;
// Which segments this dispatch shades (bindings.glsl): a segment is a row of
// gl_WorkGroupSize.x pixels, one SIMD vector of lavapipe's (which runs both sides of every
// branch its lanes could take, masked). compute/split_sum.cpp sorts a swatch's segments by what
// analytic coverage makes of them, with margins, and dispatches each class with its kernel:
// SEGMENTS_OUTSIDE: covered is exactly 0 at every pixel (no shade()), SEGMENTS_INSIDE: exactly 1
// and the camera ray hits the sphere (no backdrop()), SEGMENTS_EDGE: the rest, or every segment
// when supersampling (the whole kernel).
layout(constant_id = SPEC_SEGMENTS) const int SEGMENTS = 0;
const int SEGMENTS_EDGE = 0;
const int SEGMENTS_OUTSIDE = 1;
const int SEGMENTS_INSIDE = 2;
// Four segments per texel, each the bits (y << 16) | x of its first pixel (batch_plan.hpp's
// segment_code); the dispatch's segment of an invocation is pc.segment_base +
// gl_WorkGroupID.x * gl_WorkGroupSize.y + gl_LocalInvocationID.y.
layout(binding = BINDING_SEGMENTS) uniform samplerBuffer segment_texels;
// Per pixel: the radiance a white furnace would lose to the truncated interior bounces (the
// weight still inside after the last chord, times the share that entered), max over rgb.
layout(std430, binding = BINDING_TRUNCATION) writeonly buffer Truncation { float truncated[]; };
float g_truncated = 0.0;  // set by shade() for the pixel being shaded

layout(push_constant) uniform Push {
  int size;
  int job_base;      // first material of this dispatch
  int segment_base;  // this dispatch's first entry of segment_texels
  int transmission_samples;  // paths per shading point through a rough transmissive ball (2^k <= 64)
  int bounces;               // interior chords traced
  int pad0, pad1, pad2;
  vec4 matte_color;  // OUTPUT_DISPLAY: display_pixel's colour (tonemap.glsl; the rest: constants)
  vec4 env_frame;  // world -> the environment map's frame (environment.glsl)
} pc;

#include "environment.glsl"
#include "backdrop.glsl"
#include "material.glsl"
#include "layers.glsl"

vec3 scene_radiance(vec3 o, vec3 d) { return scene_radiance_for(BACKGROUND, o, d); }
vec3 scene_radiance_lobe(vec3 o, vec3 d, float roughness) {
  return scene_lobe_radiance_for(BACKGROUND, o, d, roughness);
}
#define TRANSMISSION_FILTERED_EXIT
#include "transmission.glsl"
#define TEXTURE_SLOT_COUNT 17
#include "texture_types.glsl"
layout(std430, binding = BINDING_TEXTURE_TABLE) readonly buffer TextureTable { GpuTexture textures[]; };
layout(std430, binding = BINDING_TEXELS) readonly buffer Texels { uint texels[]; };
layout(std430, binding = BINDING_MATERIAL_SLOTS) readonly buffer MaterialSlots { GpuTextureSlot material_slots[]; };
#include "textures.glsl"
#include "surface.glsl"

// The lighting of a shading point: the prefiltered radiance along `dir` for `roughness`, and
// the irradiance at `n`. `table` is the point's first entry in env_table (ENV_TABLE), where
// env_table.comp stored the same lookups at the same directions.
#if defined(ENV_TABLE)
// A texel buffer, not a storage buffer: lavapipe fetches texels with vector gathers and reads
// storage buffers lane by lane (docs/performance.md).
layout(binding = BINDING_ENV_TABLE) uniform samplerBuffer env_table_texels;
vec4 env_table(int i) { return texelFetch(env_table_texels, i); }
#endif
// `f90`: what the f90 part of the albedo (B) sees of the lobe relative to the whole (the table's
// .a, env_table.comp's view_lobe_ratio; 1 without the table).
vec3 specular_light(vec3 dir, vec3 n, float roughness, float width, int table, out float f90) {
  f90 = 1.0;
#if defined(ENV_TABLE) && defined(LIGHTING_DRAFT)
  int count = env_layout.counts.x;
  return env_table(table + 1 + env_nearest_level(roughness, count)).rgb;  // as env_specular_nearest()
#elif defined(ENV_TABLE)
  int count = env_layout.counts.x;  // as env_specular(); entry 0 is env_mirror_footprint()
  float lod = env_lod(roughness, width, count);
  int i0 = min(int(floor(lod)), count - 1);
  int i1 = min(i0 + 1, count - 1);
  vec4 a = env_table(table + 1 + i0);
  if (i1 == i0) {
    f90 = a.a;
    return a.rgb;
  }
  vec4 b = mix(a, env_table(table + 1 + i1), lod - float(i0));
  f90 = b.a;
  return b.rgb;
#elif defined(LIGHTING_DRAFT)
  // Draft: one prefiltered level (nearest roughness) and spherical-harmonic irradiance.
  return env_specular_nearest(dir, n, roughness, width);
#else
  return env_specular(dir, n, roughness, width);
#endif
}
vec3 diffuse_light(vec3 n, int table) {
#if defined(LIGHTING_DRAFT)
  return env_irradiance_sh(n);
#elif defined(ENV_TABLE)
  return env_table(table).rgb;
#else
  return env_irradiance(n);
#endif
}

#if defined(FEATURE_TRANSMISSION)
// The mean of what light entering at p brings (transmission.glsl), over the shading point's
// paths: one when smooth (the path is deterministic), transmission_samples when rough. With
// dispersion, each of R, G, B follows its own index (the spec's three-IOR approximation).
vec3 transmitted_light(GpuMaterial m, vec3 p, vec3 n, vec3 v, uint job, uvec2 pixel, float alpha) {
  float ior = m.transmission.w;
  int count = alpha > 0.0 ? clamp(pc.transmission_samples, 1, 64) : 1;
  vec3 sum = vec3(0.0), lost_sum = vec3(0.0);
  vec3 lost;
  vec3 sigma = vec3(0.0);
#if defined(FEATURE_VOLUME)
  sigma = m.attenuation.rgb;
#endif
  for (int i = 0; i < count; ++i) {
    Sampler rng = sampler_start(0x5eedu, pixel, job, 0u, uint(i), uint(count));
#if defined(FEATURE_DISPERSION)
    float h = (ior - 1.0) * 0.025 * m.transmission.z;
    Sampler rng_g = rng, rng_b = rng;  // the same microfacet normals for every band
    sum.r += trace_through_sphere(p, n, v, max(ior - h, 1.0), alpha, sigma, pc.bounces, rng, lost).r;
    lost_sum.r += lost.r;
    sum.g += trace_through_sphere(p, n, v, ior, alpha, sigma, pc.bounces, rng_g, lost).g;
    lost_sum.g += lost.g;
    sum.b += trace_through_sphere(p, n, v, ior + h, alpha, sigma, pc.bounces, rng_b, lost).b;
    lost_sum.b += lost.b;
#else
    sum += trace_through_sphere(p, n, v, ior, alpha, sigma, pc.bounces, rng, lost);
    lost_sum += lost;
#endif
  }
  g_truncated = max3(lost_sum) / float(count);
  return sum / float(count);
}
#endif

// `footprint`: the pixel's width in world units at p (texture mip selection).
// `table`: the pixel's first env_table entry (ENV_TABLE).
vec3 shade(GpuMaterial material, vec3 p, vec3 v, uint job, uvec2 pixel, float footprint, int table) {
  Surface sf = surface_at(material, job, normalize(p), v, footprint);
  GpuMaterial m = sf.m;
  vec3 n = sf.n;
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return m.base_color.rgb;
  // N.V is kept >= 1e-4 at the silhouette: the lookup table is defined there, and no term
  // divides by it.
  float mu = clamp(dot(n, v), 1e-4, 1.0);
  ViewTerms t = view_terms(m, mu);
  float A = t.lut.x, B = t.lut.y;
  vec3 r_spec = reflect(-v, n);
#if defined(FEATURE_ANISOTROPY)
  // The stretched lobe by the bent normal (brdf.glsl); its albedo stays the table's.
  if (sf.aniso > 0.0) r_spec = anisotropic_reflection(n, v, sf.aniso_t, sf.aniso, t.roughness);
#endif
  // The pixel's reflected footprint (at the geometric normal): the lookups integrate over it.
  float width = pixel_reflection_width(p, v, footprint);
  float f90;
  vec3 radiance = specular_light(r_spec, n, t.roughness, width, table, f90);
  vec3 irradiance = diffuse_light(n, table);
  // The dielectric base: diffuse, or (transmission) the light that comes through the ball.
  vec3 base_light = irradiance;
#if defined(FEATURE_TRANSMISSION)
  if (t.transmission > 0.0)
  {
    base_light = mix(irradiance, transmitted_light(m, normalize(p), n, v, job, pixel, t.alpha), t.transmission);
    g_truncated *= t.diffuse_weight * max3(t.base) * t.transmission * (1.0 - t.metallic);
  }
#endif
  vec3 base = t.diffuse_weight * t.base * base_light;
  // Single scattering is lit by the prefiltered lobe; the multiple-scattering lobe, broad and
  // cosine-like, by the irradiance.
  // max(0, .): the table's float sums leave A + B a few ulps above 1 near roughness 0, and a
  // negative energy here made radiance < 0 under a bright sun.
  float e_ms = max(1.0 - (A + B), 0.0);
  // Schlick's F = f0 + (f90 - f0) s weights the lobe's grazing side more: with f90 = its lobe
  // over the whole lobe (the table's), the albedo's (f90 - f0) B part sees f90 - 1 more of it
  // (not with a film, whose Fresnel replaces Schlick's).
  float b_more = B * (f90 - 1.0) * (1.0 - t.iridescence);
  vec3 dielectric = (t.ss_dielectric + t.weight * (1.0 - t.f0) * b_more) * radiance +
                    t.ms_dielectric * e_ms * irradiance + base;
  vec3 metal = (t.ss_metal + (1.0 - t.base) * b_more) * radiance + t.ms_metal * e_ms * irradiance;
  vec3 color = mix(dielectric, metal, t.metallic);
#if defined(FEATURE_SHEEN)
  // Sheen over the whole base: a Charlie lobe, lit by the irradiance (a broad, grazing lobe);
  // the base keeps 1 - max(sheenColor) E_sheen(N.V) (the extension's albedo scaling).
  if (max3(m.sheen.rgb) > 0.0) {
    float e_sheen = sheen_albedo(mu, sheen_roughness_clamped(m.sheen.a));
    color = color * (1.0 - max3(m.sheen.rgb) * e_sheen) + m.sheen.rgb * e_sheen * irradiance;
  }
#endif
  color = color * sf.occlusion + m.emissive.rgb;
#if defined(FEATURE_CLEARCOAT)
  // The coat on top (IOR 1.5, its own roughness, the geometry normal): everything below,
  // emission included, loses what the coat reflects.
  float cc = clamp(m.clearcoat.x, 0.0, 1.0), cc_r = clamp(m.clearcoat.y, 0.0, 1.0);
  if (cc > 0.0) {
    vec3 cn = sf.coat_n;
    float mu_c = clamp(dot(cn, v), 1e-4, 1.0);
    float cc_f90;  // the coat's albedo is not split into f0 and f90 parts: unused
    vec3 cc_radiance = specular_light(reflect(-v, cn), cn, cc_r, width, table, cc_f90);  // cn = n with ENV_TABLE
    color = color * (1.0 - clearcoat_attenuation(mu_c, cc, cc_r)) +
            cc * clearcoat_albedo(mu_c, cc_r) * cc_radiance * sf.occlusion;
  }
#endif
  return color;
}

void main() {
  int segment = pc.segment_base + int(gl_WorkGroupID.x * gl_WorkGroupSize.y + gl_LocalInvocationID.y);
  uint code = floatBitsToUint(texelFetch(segment_texels, segment >> 2))[segment & 3];
  uvec3 id = uvec3((code & 0xffffu) + gl_LocalInvocationID.x, code >> 16, gl_WorkGroupID.z);
  int size = pc.size;
  if (id.x >= uint(size) || id.y >= uint(size)) return;
  uint job = uint(pc.job_base) + id.z;
  GpuMaterial m = fetch_material(job);

  float fsize = float(size);
  Coverage c = pixel_coverage(id.xy, fsize);

  vec3 sphere = vec3(0.0);
  vec3 behind = vec3(0.0);
  float covered = 0.0;  // fraction of the pixel the sphere covers
#if defined(ENV_TABLE)
  const bool analytic = true;  // the host sets ENV_TABLE only for aa 1
  int table = (int(id.y) * size + int(id.x)) * (env_layout.counts.x + 1);
#else
  const bool analytic = AA_GRID <= 1;
  int table = 0;
#endif
  if (analytic) {
    // Analytic coverage (coverage.glsl).
    covered = c.covered;
    float spread = 2.0 * TAN_HALF_FOV / fsize;
    // A segment wholly outside (inside) skips the call whose result is multiplied by 0 below;
    // that 0 stays a value of the pixel's (covered, 1 - covered: +0 there), not a literal the
    // compiler would fold, so that the arithmetic after it is the edge kernel's, bit for bit.
    if (SEGMENTS == SEGMENTS_OUTSIDE) {
      sphere = vec3(covered);
    } else if (covered > 0.0) {
      vec3 d = covered_ray(c, fsize);
      vec3 p;
      if (hit_unit_sphere(CAMERA_POS, d, p)) sphere = shade(m, p, -d, job, id.xy, spread * length(p - CAMERA_POS), table);
      else covered = 0.0;  // float rounding grazed the edge: count the pixel as background
    }
    if (SEGMENTS == SEGMENTS_INSIDE) behind = vec3(1.0 - covered);
    else if (covered < 1.0) behind = backdrop(BACKGROUND, CAMERA_POS, uncovered_ray(c, covered, fsize), spread);
    sphere *= covered;
    behind *= 1.0 - covered;
  } else {
    // Supersampling: pixels within one pixel of the silhouette take aa_grid^2 samples.
    int grid = abs(c.dist - c.silhouette) < 1.0 ? min(AA_GRID, 8) : 1;
    float spread = 2.0 * TAN_HALF_FOV / (fsize * float(grid));
    float inv = 1.0 / float(grid * grid);
    for (int sy = 0; sy < grid; ++sy) {
      for (int sx = 0; sx < grid; ++sx) {
        vec2 s = vec2(id.xy) + (vec2(sx, sy) + 0.5) / float(grid);
        vec3 d = camera_ray(s, fsize);
        vec3 p;
        if (hit_unit_sphere(CAMERA_POS, d, p)) {
          sphere += shade(m, p, -d, job, id.xy, spread * length(p - CAMERA_POS), table) * inv;
          covered += inv;
        } else {
          behind += backdrop(BACKGROUND, CAMERA_POS, d, spread) * inv;
        }
      }
    }
  }
  truncated[int(id.z) * size * size + int(id.y) * size + int(id.x)] = g_truncated * covered;
  vec4 result = BACKGROUND == BACKGROUND_MATTE ? vec4(sphere, covered)
                                                  : vec4(sphere + behind, 1.0);
#if defined(OUTPUT_DISPLAY)
  display_pixels[int(id.z) * size * size + int(id.y) * size + int(id.x)] =
      display_pixel(result, TONEMAP, MATTE, pc.matte_color.rgb);
#else
  pixels[int(id.z) * size * size + int(id.y) * size + int(id.x)] = result;
#endif
}
