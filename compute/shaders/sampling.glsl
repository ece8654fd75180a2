// Low-discrepancy sequences and microfacet sampling.
#ifndef SWATCHD_SAMPLING_GLSL
#define SWATCHD_SAMPLING_GLSL
#include "common.glsl"

float radical_inverse(uint bits) {
  bits = (bits << 16u) | (bits >> 16u);
  bits = ((bits & 0x55555555u) << 1u) | ((bits & 0xAAAAAAAAu) >> 1u);
  bits = ((bits & 0x33333333u) << 2u) | ((bits & 0xCCCCCCCCu) >> 2u);
  bits = ((bits & 0x0F0F0F0Fu) << 4u) | ((bits & 0xF0F0F0F0u) >> 4u);
  bits = ((bits & 0x00FF00FFu) << 8u) | ((bits & 0xFF00FF00u) >> 8u);
  return float(bits) * 2.3283064365386963e-10;  // / 2^32, always < 1
}

// Point i of an n-point Hammersley set; both coordinates in [0, 1).
vec2 hammersley(uint i, uint n) { return vec2(float(i) / float(n), radical_inverse(i)); }

// An orthonormal frame around n (Duff et al. 2017, branchless and stable for every n).
void orthonormal_basis(vec3 n, out vec3 t, out vec3 b) {
  float s = n.z >= 0.0 ? 1.0 : -1.0;
  float a = -1.0 / (s + n.z);
  float c = n.x * n.y * a;
  t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
  b = vec3(c, s + n.y * n.y * a, -n.y);
}

// Visible-normal sampling of isotropic GGX (Dupuy & Benyoub 2023, spherical caps), in the
// tangent frame (z = normal). At alpha = 0 it returns exactly the normal, so the mirror needs no
// special case and the GGX distribution is never evaluated at alpha 0.
vec3 sample_ggx_vndf(vec3 v, float alpha, vec2 u) {
  vec3 vh = normalize(vec3(alpha * v.x, alpha * v.y, v.z));
  float phi = TWO_PI * u.x;
  float z = (1.0 - u.y) * (1.0 + vh.z) - vh.z;  // u.y < 1, so z > -vh.z: the cap, never empty
  float sin_theta = sqrt(clamp(1.0 - z * z, 0.0, 1.0));
  vec3 h = vec3(sin_theta * cos(phi), sin_theta * sin(phi), z) + vh;
  vec3 m = vec3(alpha * h.x, alpha * h.y, max(h.z, 0.0));
  float len = length(m);
  return len > 0.0 ? m / len : vec3(0.0, 0.0, 1.0);
}

// The same for anisotropic GGX (alphas (a_t, a_b) along the frame's x and y): the view is
// stretched by the alphas, a normal sampled on the isotropic unit-roughness cap, and stretched
// back (Heitz 2018's construction).
vec3 sample_ggx_vndf_aniso(vec3 v, vec2 a, vec2 u) {
  vec3 vh = normalize(vec3(a.x * v.x, a.y * v.y, v.z));
  float phi = TWO_PI * u.x;
  float z = (1.0 - u.y) * (1.0 + vh.z) - vh.z;
  float sin_theta = sqrt(clamp(1.0 - z * z, 0.0, 1.0));
  vec3 h = vec3(sin_theta * cos(phi), sin_theta * sin(phi), z) + vh;
  vec3 m = vec3(a.x * h.x, a.y * h.y, max(h.z, 0.0));
  float len = length(m);
  return len > 0.0 ? m / len : vec3(0.0, 0.0, 1.0);
}

// Cosine-weighted hemisphere direction (tangent frame).
vec3 sample_cosine(vec2 u) {
  float r = sqrt(u.x);
  float phi = TWO_PI * u.y;
  return vec3(r * cos(phi), r * sin(phi), sqrt(max(1.0 - u.x, 0.0)));
}

#endif
