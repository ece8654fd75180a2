// The material model shared by both integrators (split sum and Monte Carlo): the lookup table,
// and the view-dependent energy terms of the two layering models.
//
// model=physical: f = f_spec(GGX, F) + f_ms + w_d(mu_v) baseColor / pi, where f_ms is the
//   multiple-scattering lobe of Kulla & Conty 2017 ("Revisiting Physically Based Shading at
//   Imageworks"): F_ms (1 - E(mu_v)) (1 - E(mu_l)) / (pi (1 - E_avg)), F_ms = F_avg E_avg /
//   (1 - F_avg (1 - E_avg)), and w_d = 1 - max(E_total(mu_v)) (the diffuse base sees what the
//   specular layer does not reflect; MaterialX-style albedo scaling). A white dielectric or a
//   white metal under uniform light returns exactly 1.
// model=gltf: Appendix B as written: f = F D V + (1 - specular max(F(V.H))) baseColor / pi,
//   single scattering.
//
// The including kernel declares `uniform samplerBuffer lut_texels` (BINDING_LUT) and the LUT_SIZE
// constant. A texel buffer, not a storage buffer: lavapipe fetches texels with vector gathers and
// reads storage buffers lane by lane (docs/performance.md); texelFetch returns the same floats.
#ifndef SWATCHD_MATERIAL_GLSL
#define SWATCHD_MATERIAL_GLSL
#include "brdf.glsl"
#include "iridescence.glsl"

// (A, B, Dd, E_avg) at N.V = mu and roughness, bilinear between grid points.
vec4 lut_lookup(float mu, float roughness) {
  float fx = clamp(mu, 0.0, 1.0) * float(LUT_SIZE - 1);
  float fy = clamp(roughness, 0.0, 1.0) * float(LUT_SIZE - 1);
  int x0 = min(int(fx), LUT_SIZE - 2);
  int y0 = min(int(fy), LUT_SIZE - 2);
  float tx = fx - float(x0), ty = fy - float(y0);
  int i = y0 * LUT_SIZE + x0;
  vec4 a = mix(texelFetch(lut_texels, i), texelFetch(lut_texels, i + 1), tx);
  vec4 b = mix(texelFetch(lut_texels, i + LUT_SIZE), texelFetch(lut_texels, i + LUT_SIZE + 1), tx);
  return mix(a, b, ty);
}

// Kulla-Conty Fresnel of the multiple-scattering lobe.
vec3 multiple_scattering_fresnel(vec3 f_avg, float e_avg) {
  return f_avg * e_avg / (1.0 - f_avg * (1.0 - e_avg));
}

// Everything about a material that depends on the view direction only.
struct ViewTerms {
  vec3 base;          // baseColor
  vec3 f0;            // dielectric min(f0_ior * specularColor, 1)
  float weight;       // specularFactor
  float metallic;
  float roughness;
  float alpha;        // roughness^2
  vec4 lut;           // (A, B, Dd, E_avg) at mu_v
  vec3 ss_dielectric; // single-scattering albedo of the dielectric lobe at mu_v (film included)
  vec3 ss_metal;      // same for the metal lobe
  vec3 e_dielectric;  // directional albedo of the dielectric specular lobe(s) at mu_v
  vec3 e_metal;       // same for the metal lobe(s)
  vec3 ms_dielectric; // F_ms of each lobe (physical), 0 for gltf
  vec3 ms_metal;
  float diffuse_weight;  // physical: 1 - max(e_dielectric) (gltf: per direction, see below)
  float transmission;    // share of the dielectric base that is transmitted, not diffuse
  float iridescence;     // film factor (0 when the film is absent or 0 nm thick)
  vec3 f_film_dielectric, f_film_metal;  // the film's Fresnel at mu_v on each base
};

// The terms that follow from t.lut = (A, B, Dd, E_avg) at mu_v: view_terms' from the table, or
// for an anisotropic lobe in Monte Carlo an estimate of its own A and B (swatch_mc.comp).
void view_terms_from_lut(GpuMaterial m, float mu_v, inout ViewTerms t) {
  float A = t.lut.x, B = t.lut.y;
  vec3 ss_d = t.weight * (t.f0 * A + B);  // f0' = specular f0, f90' = specular
  vec3 ss_m = t.base * A + B;             // f0 = baseColor, f90 = 1
  t.transmission = 0.0;
#if defined(FEATURE_TRANSMISSION)
  t.transmission = m.params.w > 0.0 ? clamp(m.transmission.x, 0.0, 1.0) : 0.0;  // ior 0: nothing enters
#endif
  t.iridescence = 0.0;
  t.f_film_dielectric = t.f0;
  t.f_film_metal = t.base;
#if defined(FEATURE_IRIDESCENCE)
  // The film replaces the base's Fresnel over the whole lobe (evaluated at N.V, as for the
  // split sum's Fresnel); iridescence.w is the film thickness at this point (nm).
  t.iridescence = m.iridescence.w > 0.0 ? clamp(m.iridescence.x, 0.0, 1.0) : 0.0;
  if (t.iridescence > 0.0) {
    t.f_film_dielectric = iridescence_fresnel(mu_v, m.iridescence.y, m.iridescence.w, t.f0);
    t.f_film_metal = iridescence_fresnel(mu_v, m.iridescence.y, m.iridescence.w, t.base);
    ss_d = mix(ss_d, t.weight * t.f_film_dielectric * (A + B), t.iridescence);
    ss_m = mix(ss_m, t.f_film_metal * (A + B), t.iridescence);
  }
#endif
  t.ss_dielectric = ss_d;
  t.ss_metal = ss_m;
#if defined(MODEL_PHYSICAL)
  float e_ms = max(1.0 - (A + B), 0.0);  // A + B can round a few ulps above 1 (see swatch.comp)
  t.ms_dielectric = multiple_scattering_fresnel(t.weight * (t.f0 + (1.0 - t.f0) / 21.0), t.lut.w);
  t.ms_metal = multiple_scattering_fresnel(t.base + (1.0 - t.base) / 21.0, t.lut.w);
  t.e_dielectric = ss_d + t.ms_dielectric * e_ms;
  t.e_metal = ss_m + t.ms_metal * e_ms;
  t.diffuse_weight = max(1.0 - max3(t.e_dielectric), 0.0);
#else
  t.ms_dielectric = vec3(0.0);
  t.ms_metal = vec3(0.0);
  t.e_dielectric = ss_d;
  t.e_metal = ss_m;
  // The literal diffuse weight 1 - specular max(F(V.H)) averaged over the cosine lobe.
  t.diffuse_weight = max(1.0 - t.weight * (max3(t.f0) * (1.0 - t.lut.z) + t.lut.z), 0.0);
#endif
}

ViewTerms view_terms(GpuMaterial m, float mu_v) {
  ViewTerms t;
  t.base = m.base_color.rgb;
  t.f0 = dielectric_f0(m);
  t.weight = m.specular.a;
  t.metallic = clamp(m.params.x, 0.0, 1.0);
  t.roughness = clamp(m.params.y, 0.0, 1.0);
  t.alpha = t.roughness * t.roughness;
  t.lut = lut_lookup(mu_v, t.roughness);
  view_terms_from_lut(m, mu_v, t);
  return t;
}

#endif
