// KHR_materials_iridescence: a thin dielectric film on the base layer (Belcour & Barla 2017, with
// the constants of the extension's spec). Used by material.glsl's view terms and the Monte Carlo
// BSDF.
#ifndef SWATCHD_IRIDESCENCE_GLSL
#define SWATCHD_IRIDESCENCE_GLSL
#include "brdf.glsl"

// ---- iridescence: Belcour & Barla 2017 with the constants of the KHR_materials_iridescence spec

float ior_to_f0(float n_t, float n_i) {
  float r = (n_t - n_i) / (n_t + n_i);
  return r * r;
}
vec3 ior_to_f0(vec3 n_t, float n_i) {
  vec3 r = (n_t - n_i) / (n_t + n_i);
  return r * r;
}

// The spectral sensitivity of the film's interference at optical path difference opd (nm) and
// phase shift, as linear Rec.709 (the spec's Gaussian fit of the CIE XYZ curves).
vec3 film_sensitivity(float opd, vec3 shift) {
  float phase = TWO_PI * opd * 1.0e-9;
  const vec3 val = vec3(5.4856e-13, 4.4201e-13, 5.2481e-13);
  const vec3 pos = vec3(1.6810e+06, 1.7953e+06, 2.2084e+06);
  const vec3 var = vec3(4.3278e+09, 9.3046e+09, 6.6121e+09);
  vec3 xyz = val * sqrt(TWO_PI * var) * cos(pos * phase + shift) * exp(-phase * phase * var);
  xyz.x += 9.7470e-14 * sqrt(TWO_PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x) *
           exp(-4.5282e+09 * phase * phase);
  xyz /= 1.0685e-7;
  return vec3(3.2404542 * xyz.x - 1.5371385 * xyz.y - 0.4985314 * xyz.z,
              -0.9692660 * xyz.x + 1.8760108 * xyz.y + 0.0415560 * xyz.z,
              0.0556434 * xyz.x - 0.2040259 * xyz.y + 1.0572252 * xyz.z);
}

// Reflectance of air / film (film_ior, thickness_nm) / base (normal-incidence reflectance f0) at
// cos_theta: the Airy sum to second order. The film fades in over 0..30 nm (a film much thinner
// than the wavelengths is no film); total internal reflection inside the film returns 1. The
// base's IOR comes from its f0 (clamped below 1, where it would be infinite: the ior = 0 mode
// and metals with a white base get 0.9999).
vec3 iridescence_fresnel(float cos_theta, float film_ior, float thickness_nm, vec3 f0) {
  float n2 = mix(1.0, film_ior, smoothstep(0.0, 30.0, thickness_nm));
  float sin2 = (1.0 - cos_theta * cos_theta) / (n2 * n2);
  if (sin2 >= 1.0) return vec3(1.0);
  float cos2 = sqrt(1.0 - sin2);
  float r12 = ior_to_f0(n2, 1.0);
  r12 = r12 + (1.0 - r12) * schlick_weight(cos_theta);
  float t121 = 1.0 - r12;
  float phi12 = n2 < 1.0 ? PI : 0.0;
  float phi21 = PI - phi12;
  vec3 sf0 = sqrt(clamp(f0, vec3(0.0), vec3(0.9999)));
  vec3 base_ior = (1.0 + sf0) / (1.0 - sf0);
  vec3 r1 = ior_to_f0(base_ior, n2);
  vec3 r23 = r1 + (1.0 - r1) * schlick_weight(cos2);
  vec3 phi23 = vec3(base_ior.x < n2 ? PI : 0.0, base_ior.y < n2 ? PI : 0.0, base_ior.z < n2 ? PI : 0.0);
  float opd = 2.0 * n2 * thickness_nm * cos2;
  vec3 phi = vec3(phi21) + phi23;
  vec3 r123 = clamp(r12 * r23, vec3(1e-5), vec3(0.9999));
  vec3 sr123 = sqrt(r123);
  vec3 rs = t121 * t121 * r23 / (1.0 - r123);
  vec3 c1 = (rs - t121) * sr123;
  vec3 c2 = c1 * sr123;
  vec3 i = r12 + rs + c1 * 2.0 * film_sensitivity(opd, phi) + c2 * 2.0 * film_sensitivity(2.0 * opd, 2.0 * phi);
  return clamp(i, vec3(0.0), vec3(1.0));
}

#endif
