#version 460
// Monte Carlo integration of the same material model as swatch.comp (material.glsl), for the
// accurate end of the quality ladder. Per sample: a jittered camera ray over the pixel (a box
// filter), and at a hit one BSDF sample (GGX visible normals or cosine, chosen by lobe albedo)
// plus `light_samples` environment samples (luminance CDF), combined by multiple importance
// sampling with the power heuristic (sample counts in the weights). Below roughness 0.01 (alpha 1e-4) the specular lobe is a delta: it is
// evaluated exactly along the mirror direction, the other lobes still by MIS.
// Variance reduction: the diffuse base is a control variate. Its integral against the
// environment is the irradiance level (a brute-force cosine convolution), added exactly; Monte
// Carlo integrates only what differs from it (nothing for model=physical, (w_d - (1 - specular
// max(F))) baseColor/pi for model=gltf), plus the specular and multiple-scattering lobes.
// Samples come in batches of BATCH (randomised quasi-Monte Carlo, random.glsl); a batch may span
// several bounded dispatches (progressive). Per pixel: `batch_sum` holds the open batch; each
// closed batch adds its mean to `accumulator` and its luminance squared to `moments`; the host
// divides by the batch count, and the spread of batch means is the standard error.
// Transmission: each sample follows one path through the ball (transmission.glsl), at one
// wavelength when the material disperses (spectral: lambda stratified over 380..730 nm, weighted
// by spectral_rgb). The clear coat's lobe has its own two techniques (see shade_mc).
// Anisotropy (FEATURE_ANISOTROPY): the stretched GGX lobe is sampled by its visible normals and
// evaluated in the frame of its direction (in float, also under PRECISION_FP64); its albedo,
// which the lookup table does not hold, is estimated per sample (see shade_mc).
// With pc.filtered != 0 the kernel runs a deterministic pass instead (filtered_main): filtered
// importance sampling (> 0, filtered_sampling.glsl) or the texel quadrature (< 0,
// quadrature.glsl), for the jobs monte_carlo.cpp lets them cover.
// Variant defines: the feature set (see swatch.comp), MODEL_PHYSICAL / MODEL_GLTF, PRECISION_FP64 (the BRDF
// arithmetic, MIS weights and accumulation in double; directions and environment lookups stay
// float, since GLSL has no double transcendentals).
#include "bindings.glsl"
#include "common.glsl"
#include "sampling.glsl"
#include "scene.glsl"
#include "coverage.glsl"
#include "random.glsl"

#if defined(PRECISION_FP64)
#define real double
#define real3 dvec3
#define real4 dvec4
#else
#define real float
#define real3 vec3
#define real4 vec4
#endif

layout(local_size_x_id = SPEC_WORKGROUP_X, local_size_y_id = SPEC_WORKGROUP_Y) in;
layout(binding = BINDING_MATERIALS) uniform samplerBuffer material_texels;  // material_fetch.glsl
#include "material_fetch.glsl"
layout(std430, binding = BINDING_ACCUMULATOR) buffer Accumulator { real4 accumulator[]; };  // sum of batch means
layout(std430, binding = BINDING_MOMENTS) buffer Moments { real moments[]; };              // sum of mean lum^2
layout(std430, binding = BINDING_BATCH_SUM) buffer BatchSum { real4 batch_sum[]; };        // the open batch
layout(binding = BINDING_ENV_TEXELS) uniform samplerBuffer env_texels;  // texels: see equirect.glsl
layout(std140, binding = BINDING_ENV_LAYOUT) uniform EnvLayoutBlock { EnvLayout env_layout; };  // see bindings.glsl
layout(binding = BINDING_LUT) uniform samplerBuffer lut_texels;  // texels: see material.glsl
layout(std430, binding = BINDING_ENV_CDF) readonly buffer EnvCdf { float env_cdf[]; };
layout(std430, binding = BINDING_SHEEN_LUT) readonly buffer SheenLut { float sheen_lut[]; };
layout(constant_id = SPEC_LUT_SIZE) const int LUT_SIZE = 2;              // set by the host
layout(constant_id = SPEC_SHEEN_LUT_SIZE) const int SHEEN_LUT_SIZE = 2;  // set by the host

const float MIRROR_ALPHA = 1e-4;

layout(push_constant) uniform Push {
  int size;
  int job_base;
  int background;
  uint seed;
  uint first_sample;  // a multiple of sample_count; sample_count divides BATCH or is a multiple
  uint sample_count;  // this dispatch; <= 1024
  uint batch;         // samples per batch (a power of two)
  int bounces;        // interior chords traced through a transmissive ball
  int slot_base;      // job_base's slot in this chunk's buffers (each job may stop on its own)
  int light_samples;  // environment samples per path (technique 2), >= 1
  int filtered;       // > 0: filtered importance sampling with this many lobe samples per ray
  float lod_bias;     // filtered importance sampling: added to each sample's pyramid level
  vec4 env_frame;     // world -> the environment map's frame (environment.glsl)
} pc;

#include "environment.glsl"
#include "backdrop.glsl"
#include "material.glsl"
#include "layers.glsl"

vec3 scene_radiance(vec3 o, vec3 d) { return scene_radiance_for(pc.background, o, d); }
#include "transmission.glsl"
#define TEXTURE_SLOT_COUNT 17
#include "texture_types.glsl"
layout(std430, binding = BINDING_TEXTURE_TABLE) readonly buffer TextureTable { GpuTexture textures[]; };
layout(std430, binding = BINDING_TEXELS) readonly buffer Texels { uint texels[]; };
layout(std430, binding = BINDING_MATERIAL_SLOTS) readonly buffer MaterialSlots { GpuTextureSlot material_slots[]; };
#include "textures.glsl"
#include "surface.glsl"

// ---- environment importance sampling (piecewise-constant pdf over level-0 texels) ----------

// Binary search, unrolled (no loop counts against llvmpipe's per-nest iteration cap):
// 13 halvings cover n <= 8192 entries.
int find_interval(int first, int n, float u) {
  int lo = 0, hi = n;
  [[unroll]] for (int i = 0; i < 13; ++i) {
    int mid = (lo + hi) / 2;
    bool right = hi - lo > 1 && env_cdf[first + mid] <= u;
    bool left = hi - lo > 1 && !right;
    lo = right ? mid : lo;
    hi = left ? mid : hi;
  }
  return lo;
}

float env_pdf_uv(vec2 uv) {
  ivec4 c = env_layout.cdf;  // (marginal first, conditional first, width, height)
  int row = clamp(int(uv.y * float(c.w)), 0, c.w - 1);
  int col = clamp(int(uv.x * float(c.z)), 0, c.z - 1);
  float pr = env_cdf[c.x + row + 1] - env_cdf[c.x + row];
  int cf = c.y + row * (c.z + 1);
  float pc_ = env_cdf[cf + col + 1] - env_cdf[cf + col];
  float sin_theta = max(sin(uv.y * PI), 1e-6);
  return pr * pc_ * float(c.z * c.w) / (2.0 * PI * PI * sin_theta);
}

vec3 sample_environment(vec2 u, out float pdf) {
  ivec4 c = env_layout.cdf;
  int row = find_interval(c.x, c.w, u.y);
  float r0 = env_cdf[c.x + row], r1 = env_cdf[c.x + row + 1];
  int cf = c.y + row * (c.z + 1);
  int col = find_interval(cf, c.z, u.x);
  float c0 = env_cdf[cf + col], c1 = env_cdf[cf + col + 1];
  float dv = r1 > r0 ? clamp((u.y - r0) / (r1 - r0), 0.0, 1.0) : 0.5;
  float du = c1 > c0 ? clamp((u.x - c0) / (c1 - c0), 0.0, 1.0) : 0.5;
  vec2 uv = vec2((float(col) + du) / float(c.z), (float(row) + dv) / float(c.w));
  float sin_theta = max(sin(uv.y * PI), 1e-6);
  pdf = (r1 - r0) * (c1 - c0) * float(c.z * c.w) / (2.0 * PI * PI * sin_theta);
  return env_direction(uv);
}

// ---- the BSDF -----------------------------------------------------------------------------

#if defined(FEATURE_ANISOTROPY)
// (alpha_t, alpha_b) of the shading point's stretched lobe, in the frame (tx = the anisotropy
// direction, ty, n); (0, 0): the isotropic lobe. Set by shade_mc for each sample.
vec2 g_aniso_alpha = vec2(0.0);
#endif

real schlick_w(real c) {
  real m = clamp(1.0 - c, 0.0, 1.0);
  real m2 = m * m;
  return m2 * m2 * m;
}

// f(V, L) without the delta mirror lobe when `mirror`; tangent frame, z = normal.
// GGX D(H) times the height-correlated visibility G2 / (4 N.V N.L), tangent frame (z = normal),
// for alpha > 0.
real ggx_dv(real mu_v, real mu_l, real nh, real alpha) {
  real a2 = alpha * alpha;
  real d = nh * nh * (a2 - 1.0) + 1.0;
  real ggx = a2 / (real(PI) * d * d);
  real av = sqrt(mu_v * mu_v + a2 * (1.0 - mu_v * mu_v));
  real al = sqrt(mu_l * mu_l + a2 * (1.0 - mu_l * mu_l));
  return ggx * 0.5 / (mu_l * av + mu_v * al);
}

// Density of a reflected visible-normal sample: G1(V) D(H) / (4 N.V).
real ggx_vndf_pdf(vec3 v, vec3 l, real alpha) {
  vec3 h = normalize(v + l);
  real a2 = alpha * alpha;
  real nh = real(h.z);
  real d = nh * nh * (a2 - 1.0) + 1.0;
  real ggx = a2 / (real(PI) * d * d);
  real mu_v = max(real(v.z), 1e-4);
  real av = sqrt(mu_v * mu_v + a2 * (1.0 - mu_v * mu_v));
  return ggx / (2.0 * (mu_v + av));
}

// The clear coat's lobe, cc F(V.H) D V with its fixed f0 of 0.04, in its own tangent frame.
real coat_lobe(vec3 v, vec3 l, float cc, float alpha) {
  vec3 h = normalize(v + l);
  real f = real(CLEARCOAT_F0) + (1.0 - real(CLEARCOAT_F0)) * schlick_w(real(dot(v, h)));
  return real(cc) * f * ggx_dv(real(v.z), real(l.z), real(h.z), real(alpha));
}

// `base_scale` is what the sheen leaves of the whole base material (1 without sheen).
real3 eval_bsdf(ViewTerms t, GpuMaterial m, vec3 v, vec3 l, bool mirror, float base_scale) {
  real mu_v = max(real(v.z), 1e-4), mu_l = real(l.z);
  vec3 h = normalize(v + l);
  real v_dot_h = clamp(real(dot(v, h)), 0.0, 1.0);
  real s = schlick_w(v_dot_h);
  real3 f0 = real3(t.f0), base = real3(t.base);
  real3 f_d = real(t.weight) * (f0 + (1.0 - f0) * s);
  real3 f_m = base + (1.0 - base) * s;
#if defined(FEATURE_IRIDESCENCE)
  f_d = mix(f_d, real(t.weight) * real3(t.f_film_dielectric), real(t.iridescence));
  f_m = mix(f_m, real3(t.f_film_metal), real(t.iridescence));
#endif
  real spec = 0.0;
#if defined(FEATURE_ANISOTROPY)
  if (g_aniso_alpha.x > 0.0) spec = real(ggx_dv_aniso(v, l, h, g_aniso_alpha)); else
#endif
  if (!mirror) spec = ggx_dv(mu_v, mu_l, real(h.z), real(t.alpha));
  real3 diffuse = real3(base) / real(PI);
#if defined(MODEL_PHYSICAL)
  real ms_shape = 0.0;
  real one_minus_eavg = 1.0 - real(t.lut.w);
  if (one_minus_eavg > 1e-6) {
    vec4 ll = lut_lookup(float(mu_l), t.roughness);
    ms_shape = (1.0 - real(t.lut.x + t.lut.y)) * (1.0 - real(ll.x + ll.y)) / (real(PI) * one_minus_eavg);
  }
  // The diffuse base w_d baseColor/pi is the control variate: added exactly by the caller.
  real3 dielectric = f_d * spec + real3(t.ms_dielectric) * ms_shape;
  real3 metal = f_m * spec + real3(t.ms_metal) * ms_shape;
#else
  // 1 - specular max(F): F before the specular weight is f0 + (1 - f0) s.
  real3 fu = f0 + (1.0 - f0) * s;
  // Diffuse = w_d baseColor/pi (the control variate, w_d its cosine-lobe mean) + this residual.
  // Not baseColor/pi - specular max(F) baseColor/pi: at f0 -> 1 that is 1 - 1 by Monte Carlo.
  real3 dielectric = f_d * spec + (real(t.diffuse_weight) - 1.0 +
                                   min(real(t.weight) * max(fu.x, max(fu.y, fu.z)), 1.0)) *
                                      real(1.0 - t.transmission) * diffuse;
  real3 metal = f_m * spec;
#endif
  real3 result = mix(dielectric, metal, real(t.metallic)) * real(base_scale);
#if defined(FEATURE_SHEEN)
  if (mu_l > 0.0) {
    float r = sheen_roughness_clamped(m.sheen.a);
    result += real3(m.sheen.rgb) * real(charlie_d(h.z, r) * ashikhmin_v(float(mu_l), float(mu_v)));
  }
#endif
  return result;
}

// Density of the BSDF sampling technique: p_spec VNDF + (1 - p_spec) cosine.
real bsdf_pdf(ViewTerms t, vec3 v, vec3 l, real p_spec) {
  real pdf = (1.0 - p_spec) * real(max(l.z, 0.0)) / real(PI);
#if defined(FEATURE_ANISOTROPY)
  if (p_spec > 0.0 && g_aniso_alpha.x > 0.0) return pdf + p_spec * real(ggx_vndf_pdf_aniso(v, l, g_aniso_alpha));
#endif
  if (p_spec > 0.0) pdf += p_spec * ggx_vndf_pdf(v, l, real(t.alpha));
  return pdf;
}

// Power heuristic, written so that a huge or tiny ratio cannot overflow.
real mis_weight(real pdf_this, real pdf_other) {
  if (pdf_this <= 0.0) return 0.0;
  real r = pdf_other / pdf_this;
  return 1.0 / (1.0 + r * r);
}

float luminance(vec3 c) { return dot(c, vec3(0.2126, 0.7152, 0.0722)); }

real3 shade_mc(GpuMaterial material, vec3 p, vec3 v_world, uint job, float footprint, inout Sampler rng) {
  Surface sf = surface_at(material, job, p, v_world, footprint);
  GpuMaterial m = sf.m;
  vec3 n = sf.n;
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return real3(m.base_color.rgb);
  vec3 tx, ty;
  orthonormal_basis(n, tx, ty);
#if defined(FEATURE_ANISOTROPY)
  // A stretched lobe is sampled and evaluated in the frame of its direction.
  g_aniso_alpha = vec2(0.0);
  bool aniso = sf.aniso > 0.0 && anisotropic_alphas(m.params.y * m.params.y, sf.aniso).x >= MIRROR_ALPHA;
  if (aniso) {
    tx = sf.aniso_t;
    ty = cross(n, tx);
  }
#endif
  vec3 v = vec3(dot(v_world, tx), dot(v_world, ty), dot(v_world, n));
  float mu_v = clamp(v.z, 1e-4, 1.0);
  v.z = max(v.z, 1e-4);
  v = normalize(v);
  ViewTerms t = view_terms(m, mu_v);
  bool mirror = t.alpha < MIRROR_ALPHA;
#if defined(FEATURE_ANISOTROPY)
  if (aniso) {
    // The stretched lobe's own A and B (the table holds the isotropic ones), estimated by one
    // visible-normal sample: A = (1 - s) G2/G1, B = s G2/G1, s = Schlick's weight at V.H. The
    // estimate is unbiased and independent of the two techniques below, so the energy the
    // multiple-scattering lobe and the diffuse base get, 1 - E, is right on average: the
    // white furnace holds at every strength. That lobe's shape, (1 - E(mu_l)) / (1 - E_avg),
    // normalised for any roughness, is taken at the long axis's sqrt(alpha_t): at roughness 0
    // the isotropic shape would be empty.
    mirror = false;
    g_aniso_alpha = max(anisotropic_alphas(t.alpha, sf.aniso), vec2(MIRROR_ALPHA));
    vec3 h = sample_ggx_vndf_aniso(v, g_aniso_alpha, sample_2d(rng));
    float w = smith_g2_over_g1_aniso(v, reflect(-v, h), g_aniso_alpha);
    float s = schlick_weight(clamp(dot(v, h), 0.0, 1.0));
    float r_ms = sqrt(g_aniso_alpha.x);
    t.lut = vec4(w * (1.0 - s), w * s, t.lut.z, lut_lookup(mu_v, r_ms).w);
    view_terms_from_lut(m, mu_v, t);
    t.roughness = r_ms;  // eval_bsdf's multiple-scattering shape only (t.alpha stays)
  }
#endif
  real3 result = real3(0.0);
  // The diffuse base of the dielectric part, integrated exactly (the control variate).
  float base_scale = 1.0;
#if defined(FEATURE_SHEEN)
  base_scale = 1.0 - max3(m.sheen.rgb) * sheen_albedo(mu_v, sheen_roughness_clamped(m.sheen.a));
#endif
  vec3 base_light = env_irradiance(n);
#if defined(FEATURE_TRANSMISSION)
  if (t.transmission > 0.0) {
    // One path through the ball per sample (at one wavelength when dispersive).
    float ior = m.transmission.w;
    vec3 band = vec3(1.0);
#if defined(FEATURE_DISPERSION)
    float lambda = 380.0 + 350.0 * sample_2d(rng).x;
    ior = ior_at_wavelength(ior, m.transmission.z, lambda);
    band = spectral_rgb(lambda);
#endif
    vec3 sigma = vec3(0.0);
#if defined(FEATURE_VOLUME)
    sigma = m.attenuation.rgb;
#endif
    vec3 lost;
    vec3 through = band * trace_through_sphere(p, n, v_world, ior, t.alpha, sigma, pc.bounces, rng, lost);
    base_light = mix(base_light, through, t.transmission);
  }
#endif
  result += real3((1.0 - t.metallic) * t.diffuse_weight * base_scale * t.base * base_light);

  vec3 e_spec = mix(t.weight * (t.f0 * t.lut.x + t.lut.y), t.base * t.lut.x + t.lut.y, t.metallic);
#if defined(MODEL_PHYSICAL)
  vec3 e_rest = mix(t.ms_dielectric, t.ms_metal, t.metallic) * (1.0 - t.lut.x - t.lut.y);
#else
  vec3 e_rest = (1.0 - t.metallic) * t.weight * (1.0 - max3(t.f0)) * 0.1 * t.base;  // the residual's size
#endif
  if (mirror) {
    // The delta lobe, exactly: F at H = N, G2/G1 = 1, lit along the mirror direction.
    float s = schlick_weight(mu_v);
    vec3 f_d = t.weight * (t.f0 + (1.0 - t.f0) * s), f_m = t.base + (1.0 - t.base) * s;
#if defined(FEATURE_IRIDESCENCE)
    f_d = mix(f_d, t.weight * t.f_film_dielectric, t.iridescence);
    f_m = mix(f_m, t.f_film_metal, t.iridescence);
#endif
    vec3 f = mix(f_d, f_m, t.metallic) * base_scale;
    result += real3(f * env_radiance(reflect(-v_world, n)));
  }
  real p_spec = 0.0;
  real n_light = real(pc.light_samples);
  if (!mirror) {
    float ls = luminance(e_spec), lr = luminance(e_rest);
    p_spec = real(ls + lr > 0.0 ? clamp(ls / (ls + lr), 0.1, 0.9) : 0.5);
  }

  // Technique 1: sample the BSDF.
  {
    vec2 u = sample_2d(rng);
    float pick = sample_2d(rng).x;
#if defined(FEATURE_ANISOTROPY)
    vec3 l = real(pick) >= p_spec ? sample_cosine(u)
             : reflect(-v, aniso ? sample_ggx_vndf_aniso(v, g_aniso_alpha, u) : sample_ggx_vndf(v, t.alpha, u));
#else
    vec3 l = real(pick) < p_spec ? reflect(-v, sample_ggx_vndf(v, t.alpha, u)) : sample_cosine(u);
#endif
    if (l.z > 0.0) {
      vec3 lw = tx * l.x + ty * l.y + n * l.z;
      vec2 uv = env_uv(lw);
      real pdf_b = bsdf_pdf(t, v, l, p_spec);
      real pdf_e = real(env_pdf_uv(uv));
      if (pdf_b > 0.0) {
        real3 f = eval_bsdf(t, m, v, l, mirror, base_scale);
        result += f * real(l.z) * real3(env_bilinear_uv(env_layout.spec[0], uv)) * (mis_weight(pdf_b, n_light * pdf_e) / pdf_b);
      }
    }
  }
  // Technique 2: sample the environment, light_samples times (MIS counts them: the power
  // heuristic of n_light pdf_e against pdf_b, each sample weighted 1 / n_light).
  for (int i = 0; i < pc.light_samples; ++i) {
    float pdf_e_f;
    vec3 lw = sample_environment(sample_2d(rng), pdf_e_f);
    vec3 l = vec3(dot(lw, tx), dot(lw, ty), dot(lw, n));
    real pdf_e = real(pdf_e_f);
    if (l.z > 0.0 && pdf_e > 0.0) {
      real pdf_b = bsdf_pdf(t, v, l, p_spec);
      real3 f = eval_bsdf(t, m, v, l, mirror, base_scale);
      result += f * real(l.z) * real3(env_radiance(lw)) * (mis_weight(n_light * pdf_e, pdf_b) / (n_light * pdf_e));
    }
  }
  result = result * real(sf.occlusion) + real3(m.emissive.rgb);
#if defined(FEATURE_CLEARCOAT)
  // The coat on top (IOR 1.5, its own roughness and normal): everything below, emission
  // included, keeps 1 - what the coat takes; the coat's own lobe is integrated here by its own
  // two techniques (a visible-normal sample and an environment sample, power-heuristic MIS), a
  // delta below alpha 1e-4; its multiple-scattering share (model=physical) is lit by the
  // irradiance, as in swatch.comp.
  float cc = clamp(m.clearcoat.x, 0.0, 1.0), cc_r = clamp(m.clearcoat.y, 0.0, 1.0);
  if (cc > 0.0) {
    vec3 cn = sf.coat_n;
    float mu_c = clamp(dot(cn, v_world), 1e-4, 1.0);
    result *= real(1.0 - clearcoat_attenuation(mu_c, cc, cc_r));
    float cc_alpha = cc_r * cc_r;
    vec3 cx, cy;
    orthonormal_basis(cn, cx, cy);
    vec3 vc = normalize(vec3(dot(v_world, cx), dot(v_world, cy), max(dot(v_world, cn), 1e-4)));
    real3 coat = real3(0.0);
    if (cc_alpha < MIRROR_ALPHA) {
      coat += real(cc * (CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * schlick_weight(mu_c))) *
              real3(env_radiance(reflect(-v_world, cn)));
    } else {
      {  // the coat lobe's visible normals
        vec3 l = reflect(-vc, sample_ggx_vndf(vc, cc_alpha, sample_2d(rng)));
        if (l.z > 0.0) {
          vec3 lw = cx * l.x + cy * l.y + cn * l.z;
          real pdf_c = ggx_vndf_pdf(vc, l, real(cc_alpha));
          real pdf_e = real(env_pdf_uv(env_uv(lw)));
          real f = coat_lobe(vc, l, cc, cc_alpha);
          if (pdf_c > 0.0) coat += f * real(l.z) * real3(env_radiance(lw)) * (mis_weight(pdf_c, pdf_e) / pdf_c);
        }
      }
      {  // the environment
        float pdf_e_f;
        vec3 lw = sample_environment(sample_2d(rng), pdf_e_f);
        vec3 l = vec3(dot(lw, cx), dot(lw, cy), dot(lw, cn));
        real pdf_e = real(pdf_e_f);
        if (l.z > 0.0 && pdf_e > 0.0) {
          real pdf_c = ggx_vndf_pdf(vc, l, real(cc_alpha));
          real f = coat_lobe(vc, l, cc, cc_alpha);
          coat += f * real(l.z) * real3(env_radiance(lw)) * (mis_weight(pdf_e, pdf_c) / pdf_e);
        }
      }
    }
    coat += real(cc * clearcoat_ms_albedo(mu_c, cc_r)) * real3(env_irradiance(cn));
    result += coat * real(sf.occlusion);
  }
#endif
  return result;
}

#include "filtered_sampling.glsl"
#include "quadrature.glsl"

// Camera rays first_sample .. first_sample + sample_count - 1 of `batch` per pixel, at Hammersley
// points of the pixel (the quadrature: its own count, at the centres of a square grid): each
// adds its shade and 1 to batch_sum where it hits the sphere; the last
// one resolves the pixel. The silhouette is covered analytically (coverage.glsl): the sphere's
// part is the mean of the rays that hit (the covered centroid's ray when none did), the rest
// is the backdrop along the uncovered centroid's ray.
void filtered_main(uvec3 id, uint index) {
  uint job = uint(pc.job_base) + id.z;
  GpuMaterial m = fetch_material(job);
  float fsize = float(pc.size);
  float spread = 2.0 * TAN_HALF_FOV / fsize;
  uint rays = max(pc.batch, 1u);
  uint pixel_rays = rays;
  if (pc.filtered < 0) {
    // The quadrature: one ray where the pixel's reflections turn little, a square grid of them
    // toward the silhouette (Q_RAY_K x the radial turn over the centre's a side), the most
    // where the pixel's centre misses the sphere.
    vec3 p0;
    vec3 d0 = camera_ray(vec2(id.xy) + 0.5, fsize);
    float radial = 1e9;
    if (hit_unit_sphere(CAMERA_POS, d0, p0)) {
      float mu = max(dot(normalize(p0), -d0), 1e-4);
      radial = (2.0 * CAMERA_POS.z / mu - 1.0) / (2.0 * CAMERA_POS.z - 1.0);
    }
    float side = clamp(ceil(radial * Q_RAY_K), 1.0, floor(sqrt(float(rays))));
    pixel_rays = uint(side * side);
  }
  uint side_rays = uint(sqrt(float(pixel_rays)) + 0.5);
  real4 sum = real4(0.0);
  for (uint k = pc.first_sample; k < min(pc.first_sample + pc.sample_count, pixel_rays); ++k) {
    vec2 at = vec2(id.xy) + (pc.filtered < 0 ? (vec2(k % side_rays, k / side_rays) + 0.5) / float(side_rays)
                                              : hammersley_shifted(k, pixel_rays, vec2(0.0)));
    // The lobe set's shift: per camera ray and per pixel (an R2 sequence over both), which turns
    // the fixed set's structured error into noise. Measured (64 x 64, physical), worst over the
    // panel with / without: studio 9.02 / 11.98 at 16 x 2, 6.25 / 6.52 at 32 x 4; warehouse
    // 14.73 / 15.68 at 16 x 2, 10.05 / 10.05 at 32 x 4 (there gold r0.3 and r1 lose 0.8).
    const vec2 r2 = vec2(0.7548776662, 0.5698402910);
    vec2 shift = fract(r2 * float(k) + r2 * float(id.x * 7u + id.y * 131u));
    vec3 d = camera_ray(at, fsize);
    vec3 p;
    if (hit_unit_sphere(CAMERA_POS, d, p)) {
      float fp = spread * length(p - CAMERA_POS);
      // The ray's reflected footprint, 4 x its share of the pixel, times 1/4: a bilinear read of
      // level l spans a tent 2 x 2^l texels wide, so the nominal level over-blurs by one (under
      // the warehouse, 32 x 4: gold r0 / r0.05 / black r0.05 ior 0 at 9.5 / 8.2 / 8.8 against
      // 11.1 / 11.0 / 12.2 per 255 at 1, 13.3 / 9.3 / 9.7 at 0).
      if (pc.filtered < 0)
        sum += real4(shade_quadrature(m, normalize(p), -d, job, fp, at, 1.0 / float(side_rays)), 1.0);
      else
        sum += real4(shade_fis(m, normalize(p), -d, job, fp, pc.filtered, shift,
                               fp * fp / float(rays)), 1.0);
    }
  }
  real4 acc = batch_sum[index] + sum;
  if (pc.first_sample + pc.sample_count < rays) {
    batch_sum[index] = acc;
    return;
  }
  Coverage c = pixel_coverage(id.xy, fsize);
  real3 sphere = real3(0.0);
  if (acc.a > 0.0) {
    sphere = acc.rgb / acc.a;
  } else if (c.covered > 0.0) {
    vec3 d = covered_ray(c, fsize);
    vec3 p;
    if (hit_unit_sphere(CAMERA_POS, d, p)) {
      float fp = spread * length(p - CAMERA_POS);
      sphere = pc.filtered < 0 ? shade_quadrature(m, normalize(p), -d, job, fp, vec2(id.xy) + 0.5, 1.0)
                               : shade_fis(m, normalize(p), -d, job, fp, pc.filtered, vec2(0.0), 0.25 * fp * fp);
    }
  }
  vec3 back = c.covered < 1.0 ? backdrop(pc.background, CAMERA_POS, uncovered_ray(c, c.covered, fsize), spread)
                              : vec3(0.0);
  accumulator[index] = real4(real(c.covered) * sphere + real(1.0 - c.covered) * real3(back),
                             real(c.covered));
  moments[index] = 0.0;
  batch_sum[index] = real4(0.0);
}

void main() {
  uvec3 id = gl_GlobalInvocationID;
  if (pc.filtered != 0) {
    if (id.x >= uint(pc.size) || id.y >= uint(pc.size)) return;
    filtered_main(id, (uint(pc.slot_base) + id.z) * uint(pc.size * pc.size) + id.y * uint(pc.size) + id.x);
    return;
  }
  int size = pc.size;
  if (id.x >= uint(size) || id.y >= uint(size)) return;
  uint job = uint(pc.job_base) + id.z;
  GpuMaterial m = fetch_material(job);
  float fsize = float(size);
  float spread = 2.0 * TAN_HALF_FOV / fsize;
  real4 sum = real4(0.0);
  uint count = min(pc.sample_count, 1024u);
  uint batch_size = max(pc.batch, 1u);
  uint index = (uint(pc.slot_base) + id.z) * uint(size * size) + id.y * uint(size) + id.x;  // in the chunk
  for (uint i = 0u; i < count; ++i) {
    uint k = pc.first_sample + i;
    Sampler rng = sampler_start(pc.seed, id.xy, job, k / batch_size, k % batch_size, batch_size);
    vec2 s = vec2(id.xy) + sample_2d(rng);
    vec3 d = camera_ray(s, fsize);
    vec3 p;
    if (hit_unit_sphere(CAMERA_POS, d, p)) {
      sum += real4(shade_mc(m, normalize(p), -d, job, spread * length(p - CAMERA_POS), rng), 1.0);
    } else {
      sum.rgb += real3(backdrop(pc.background, CAMERA_POS, d, spread));
    }
    if ((k + 1u) % batch_size == 0u) {  // a batch closes: fold its mean into the moments
      real4 mean = (batch_sum[index] + sum) / real(batch_size);
      accumulator[index] += mean;
      real lum = dot(mean.rgb, real3(0.2126, 0.7152, 0.0722));
      moments[index] += lum * lum;
      batch_sum[index] = real4(0.0);
      sum = real4(0.0);
    }
  }
  batch_sum[index] += sum;
}
