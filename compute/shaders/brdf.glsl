// The glTF 2.0 metallic-roughness BRDF pieces (Appendix B), with KHR_materials_ior and
// KHR_materials_specular. Everything here is finite for every valid input: see the comments.
#ifndef SWATCHD_BRDF_GLSL
#define SWATCHD_BRDF_GLSL
#include "common.glsl"

// Schlick's weight (1 - c)^5, clamped so a cosine a hair above 1 cannot go negative.
float schlick_weight(float c) {
  float m = clamp(1.0 - c, 0.0, 1.0);
  float m2 = m * m;
  return m2 * m2 * m;
}

// Height-correlated Smith G2 divided by G1(V): the weight of a visible-normal sample.
// Written as mu_l (mu_v + a_v) / (mu_l a_v + mu_v a_l), a(mu) = sqrt(mu^2 + alpha^2 (1 - mu^2)):
// no tan(theta), so it stays finite at grazing angles (mu -> 0) and equals 1 at alpha = 0.
float smith_g2_over_g1(float mu_v, float mu_l, float alpha) {
  float a2 = alpha * alpha;
  float av = sqrt(mu_v * mu_v + a2 * (1.0 - mu_v * mu_v));
  float al = sqrt(mu_l * mu_l + a2 * (1.0 - mu_l * mu_l));
  float den = mu_l * av + mu_v * al;
  return den > 0.0 ? mu_l * (mu_v + av) / den : 0.0;
}

// GGX normal distribution; callers guarantee alpha > 0 (the prefilter levels start at r = 0.2).
float ggx_d(float n_dot_h, float alpha) {
  float a2 = alpha * alpha;
  float d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
  return a2 / (PI * d * d);
}

// ---- KHR_materials_anisotropy (the FEATURE_ANISOTROPY variant) ------------------------------
// The lobe is GGX stretched in the frame (t, b, n), t the anisotropy direction: roughness
// alpha_t = mix(alpha, 1, strength^2) along t, alpha_b = alpha across it (the extension's rule).
vec2 anisotropic_alphas(float alpha, float strength) {
  return vec2(mix(alpha, 1.0, strength * strength), alpha);
}

// length(alpha_t w.x, alpha_b w.y, w.z) for a unit w in the (t, b, n) frame: Smith's
// Lambda(w) = (that / w.z - 1) / 2, and at alpha_t = alpha_b = alpha the isotropic
// sqrt(mu^2 + alpha^2 (1 - mu^2)).
float anisotropic_extent(vec3 w, vec2 a) { return length(vec3(a.x * w.x, a.y * w.y, w.z)); }

// Anisotropic GGX D(H) (Heitz 2014): 1 / (pi a_t a_b (h_t^2/a_t^2 + h_b^2/a_b^2 + h_n^2)^2),
// written as (a_t a_b)^3 / (pi |f|^4), f = (a_b h_t, a_t h_b, a_t a_b h_n): no division by an
// alpha, finite for alphas >= 1e-4 (the callers clamp).
float ggx_d_aniso(vec3 h, vec2 a) {
  float ab = a.x * a.y;
  vec3 f = vec3(a.y * h.x, a.x * h.y, ab * h.z);
  float f2 = dot(f, f);
  return f2 > 0.0 ? ab * ab * ab / (PI * f2 * f2) : 0.0;
}

// D(H) times the height-correlated visibility G2 / (4 N.V N.L), for v.z, l.z > 0.
float ggx_dv_aniso(vec3 v, vec3 l, vec3 h, vec2 a) {
  float den = l.z * anisotropic_extent(v, a) + v.z * anisotropic_extent(l, a);
  return den > 0.0 ? ggx_d_aniso(h, a) * 0.5 / den : 0.0;
}

// G2 / G1(V), the weight of a visible-normal sample (the isotropic smith_g2_over_g1's form).
float smith_g2_over_g1_aniso(vec3 v, vec3 l, vec2 a) {
  float av = anisotropic_extent(v, a), al = anisotropic_extent(l, a);
  float den = l.z * av + v.z * al;
  return den > 0.0 && l.z > 0.0 ? l.z * (v.z + av) / den : 0.0;
}

// Density of a reflected visible-normal sample: G1(V) D(H) / (4 N.V) = D / (2 (N.V + extent)).
float ggx_vndf_pdf_aniso(vec3 v, vec3 l, vec2 a) {
  vec3 h = normalize(v + l);
  return ggx_d_aniso(h, a) / (2.0 * (v.z + anisotropic_extent(v, a)));
}

// The split sum's stand-in for the stretched lobe (the bent normal of the Khronos sample renderer
// and Filament): the mirror direction about a normal bent away from n, by
// 1 - (1 - strength (1 - roughness))^4, towards v's projection onto the plane of n and t (the
// plane the stretched lobe spreads in), so that the environment is seen from along t.
vec3 anisotropic_reflection(vec3 n, vec3 v, vec3 t, float strength, float roughness) {
  vec3 b = cross(n, t);
  vec3 n_a = cross(cross(b, v), b);  // v without its b component
  float keep = 1.0 - strength * (1.0 - roughness);
  keep *= keep;
  keep *= keep;
  vec3 bent = mix(n_a, n, keep);
  float l = length(bent);
  return reflect(-v, l > 1e-6 ? bent / l : n);
}

// The dielectric reflectance at normal incidence per KHR_materials_specular, before the
// specular weight: min(f0_ior * specularColor, 1). In the ior = 0 mode f0_ior is exactly 1.
vec3 dielectric_f0(GpuMaterial m) { return min(vec3(m.params.z) * m.specular.rgb, vec3(1.0)); }

#endif
