// Filtered importance sampling (Krivanek & Colbert 2008), swatch_mc.comp's other deterministic
// integrator of opaque materials (quality.filtered_samples > 0; on no rung: docs/quality.md).
// Included by swatch_mc.comp after eval_bsdf and ggx_vndf_pdf, which it calls.
// Deterministic and noise-free: per camera ray, `n_spec` GGX visible-normal samples and n_spec / 4
// (at least 4) cosine samples from one fixed Hammersley set (the same count for every pixel, so
// SIMD lanes do not diverge; shifted per camera ray and pixel by `shift`), combined by the
// balance heuristic over the two fixed counts. Each sample reads the box-filtered pyramid of level 0 at the level whose
// texels span 1 / (sample density) plus the solid angle the ray's share of the pixel reflects to
// (4 x its area on the image plane at the hit: dw_r = 4 N.V dw_n, dw_n = dA / N.V; taken at 1/4,
// see filtered_main). The diffuse
// base is the exact irradiance level, as in shade_mc. Opaque materials without a clear coat or
// anisotropy only: monte_carlo.cpp keeps the Monte Carlo path for the others.
#ifndef SWATCHD_FILTERED_SAMPLING_GLSL
#define SWATCHD_FILTERED_SAMPLING_GLSL

// Point i of n of the Hammersley set (sampling.glsl), both coordinates centred in their strata
// (for n a power of two), shifted (mod 1).
vec2 hammersley_shifted(uint i, uint n, vec2 shift) {
  return fract(hammersley(i, n) + vec2(0.5 / float(n)) + shift);
}

real3 shade_fis(GpuMaterial material, vec3 p, vec3 v_world, uint job, float footprint, int n_spec,
                vec2 shift, float omega_pixel) {
  Surface sf = surface_at(material, job, p, v_world, footprint);
  GpuMaterial m = sf.m;
  vec3 n = sf.n;
  if ((m.flags.x & MATERIAL_UNLIT) != 0u) return real3(m.base_color.rgb);
  vec3 tx, ty;
  orthonormal_basis(n, tx, ty);
  vec3 v = vec3(dot(v_world, tx), dot(v_world, ty), dot(v_world, n));
  float mu_v = clamp(v.z, 1e-4, 1.0);
  v.z = max(v.z, 1e-4);
  v = normalize(v);
  ViewTerms t = view_terms(m, mu_v);
  bool mirror = t.alpha < MIRROR_ALPHA;
  float base_scale = 1.0;
#if defined(FEATURE_SHEEN)
  base_scale = 1.0 - max3(m.sheen.rgb) * sheen_albedo(mu_v, sheen_roughness_clamped(m.sheen.a));
#endif
  real3 result = real3((1.0 - t.metallic) * t.diffuse_weight * base_scale * t.base * env_irradiance(n));
  if (mirror) {
    // The delta lobe, as shade_mc, lit by the pyramid over the pixel's reflected footprint.
    float s = schlick_weight(mu_v);
    vec3 f_d = t.weight * (t.f0 + (1.0 - t.f0) * s), f_m = t.base + (1.0 - t.base) * s;
#if defined(FEATURE_IRIDESCENCE)
    f_d = mix(f_d, t.weight * t.f_film_dielectric, t.iridescence);
    f_m = mix(f_m, t.f_film_metal, t.iridescence);
#endif
    vec2 uv = env_uv(reflect(-v_world, n));
    result += real3(mix(f_d, f_m, t.metallic) * base_scale *
                    env_box_uv(uv, env_box_lod(uv, omega_pixel, 0.0)));
  }
  int n_cos = max(n_spec / 4, 4);
  real ns = mirror ? 0.0 : real(n_spec), nc = real(n_cos);
  int total = mirror ? n_cos : n_spec + n_cos;
  for (int i = 0; i < total; ++i) {
    bool spec_sample = i < int(ns);
    vec2 u = spec_sample ? hammersley_shifted(uint(i), uint(n_spec), shift)
                         : hammersley_shifted(uint(i - int(ns)), uint(n_cos), shift.yx);
    vec3 l = spec_sample ? reflect(-v, sample_ggx_vndf(v, t.alpha, u)) : sample_cosine(u);
    if (l.z <= 0.0) continue;
    real density = nc * real(l.z) / real(PI);
    if (!mirror) density += ns * ggx_vndf_pdf(v, l, real(t.alpha));
    if (density <= 0.0) continue;
    vec3 lw = tx * l.x + ty * l.y + n * l.z;
    vec2 uv = env_uv(lw);
    vec3 radiance = env_box_uv(uv, env_box_lod(uv, float(1.0 / density) + omega_pixel, pc.lod_bias));
    result += eval_bsdf(t, m, v, l, mirror, base_scale) * real(l.z) * real3(radiance) / density;
  }
  return result * real(sf.occlusion) + real3(m.emissive.rgb);
}

#endif
