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

// The dielectric reflectance at normal incidence per KHR_materials_specular, before the
// specular weight: min(f0_ior * specularColor, 1). In the ior = 0 mode f0_ior is exactly 1.
vec3 dielectric_f0(GpuMaterial m) { return min(vec3(m.params.z) * m.specular.rgb, vec3(1.0)); }

#endif
