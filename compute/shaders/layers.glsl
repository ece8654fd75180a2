// The layers around the base (iridescence, the film on the base's Fresnel, is iridescence.glsl):
// KHR_materials_sheen (a Charlie lobe over the base) and KHR_materials_clearcoat (a GGX coat of
// fixed IOR 1.5 on top). Shared by both integrators.
//
// The including kernel declares `buffer { float sheen_lut[]; }` (BINDING_SHEEN_LUT:
// SHEEN_LUT_SIZE^2 directional albedos of the sheen lobe, x = N.V, y = sheen roughness, computed
// at build time, compute/sheen_albedo.hpp) and has included material.glsl.
#ifndef SWATCHD_LAYERS_GLSL
#define SWATCHD_LAYERS_GLSL

// ---- sheen: the Charlie distribution (Estevez & Kulla 2017) with Ashikhmin's visibility ------

// Sheen roughness is clamped to [0.07, 1]: below, the lobe is a sliver at grazing angles that no
// table resolves (three.js uses the same floor).
float sheen_roughness_clamped(float r) { return clamp(r, 0.07, 1.0); }

float charlie_d(float n_dot_h, float roughness) {
  float inv_alpha = 1.0 / (roughness * roughness);
  float sin2 = max(1.0 - n_dot_h * n_dot_h, 0.0);
  return (2.0 + inv_alpha) * pow(sin2, 0.5 * inv_alpha) / TWO_PI;
}

float ashikhmin_v(float n_dot_l, float n_dot_v) {
  return 1.0 / (4.0 * (n_dot_l + n_dot_v - n_dot_l * n_dot_v));
}

// Directional albedo of the sheen lobe (for sheen colour 1) at N.V = mu.
float sheen_albedo(float mu, float roughness) {
  float fx = clamp(mu, 0.0, 1.0) * float(SHEEN_LUT_SIZE - 1);
  float fy = clamp((roughness - 0.07) / 0.93, 0.0, 1.0) * float(SHEEN_LUT_SIZE - 1);
  int x0 = min(int(fx), SHEEN_LUT_SIZE - 2);
  int y0 = min(int(fy), SHEEN_LUT_SIZE - 2);
  float tx = fx - float(x0), ty = fy - float(y0);
  float a = mix(sheen_lut[y0 * SHEEN_LUT_SIZE + x0], sheen_lut[y0 * SHEEN_LUT_SIZE + x0 + 1], tx);
  float b = mix(sheen_lut[(y0 + 1) * SHEEN_LUT_SIZE + x0], sheen_lut[(y0 + 1) * SHEEN_LUT_SIZE + x0 + 1], tx);
  return mix(a, b, ty);
}

// ---- clearcoat: IOR 1.5 (f0 = 0.04), its own roughness, the geometry normal ------------------

const float CLEARCOAT_F0 = 0.04;

// The share of the coat's directional albedo at N.V = mu that its multiple-scattering lobe
// carries (Kulla-Conty, as material.glsl): model=physical only, 0 for model=gltf.
float clearcoat_ms_albedo(float mu, float roughness) {
#if defined(MODEL_PHYSICAL)
  vec4 l = lut_lookup(mu, roughness);
  float f_avg = CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) / 21.0;
  return multiple_scattering_fresnel(vec3(f_avg), l.w).x * max(1.0 - (l.x + l.y), 0.0);
#else
  return 0.0;
#endif
}

// The coat's directional albedo at N.V = mu: the GGX lobe's single scattering from the LUT
// plus its multiple scattering (clearcoat_ms_albedo).
float clearcoat_albedo(float mu, float roughness) {
  vec4 l = lut_lookup(mu, roughness);
  return CLEARCOAT_F0 * l.x + l.y + clearcoat_ms_albedo(mu, roughness);
}

// What the coat takes from the layers below, seen at N.V = mu, for coat factor `cc`.
// physical: its albedo (energy conserving: coat + transmitted = 1 for a white furnace);
// gltf: the spec's cc * Fresnel(N.V) (KHR_materials_clearcoat).
float clearcoat_attenuation(float mu, float cc, float roughness) {
#if defined(MODEL_PHYSICAL)
  return cc * clearcoat_albedo(mu, roughness);
#else
  return cc * (CLEARCOAT_F0 + (1.0 - CLEARCOAT_F0) * schlick_weight(mu));
#endif
}

#endif
