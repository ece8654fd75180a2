// Light through the sphere (KHR_materials_transmission, _volume, _dispersion), traced exactly:
// the swatch is one analytic unit sphere, so every interior path is a chain of chords.
//
// The outer reflection and the share of light that enters are the material model's (material.glsl:
// the base layer gets 1 - max(E_specular)); this file returns what that entering light carries
// to the eye, per unit of entering energy.
//
// - Solid (FEATURE_VOLUME, thicknessFactor > 0): the ray refracts in at the entry point (Snell,
//   relative index ior), crosses the ball along a chord of length 2 cos(theta_t), loses
//   exp(-sigma x) to Beer-Lambert absorption (sigma = -ln(attenuationColor) / attenuationDistance),
//   and at the far side splits by the exact unpolarised dielectric Fresnel reflectance (total
//   internal reflection gives 1): the refracted part leaves and sees the scene, the reflected part
//   continues inside. Up to `bounces` chords are followed; the weight still inside after the last
//   one is the energy left out (at most max_R (1 - R) R^n = n^n / (n+1)^(n+1) of what entered,
//   below 1 / (e (n + 1)); tests/compute/transmission_test.cpp checks the bound).
// - Thin-walled (no volume): the surface is a sheet of the material, so a smooth one does not bend
//   rays; the ray crosses the empty ball to the back wall, where it splits by the same Fresnel
//   (the sheet seen from inside), and so on. No absorption (the sheet has no thickness).
// - Roughness: at every crossing the interface is a GGX microsurface (alpha = roughness^2): a
//   visible normal is sampled (sampling.glsl) and the ray refracts or reflects about it, with both
//   branches kept (the exit is added, the reflection continues), so a path is exact in Fresnel
//   and random only in its microfacet normals. A sample that a single microfacet bounce sends to
//   the wrong side of the macro surface is redirected about the macro normal instead of being
//   dropped: energy stays conserved (a stand-in for the microsurface's multiple scattering,
//   Heitz et al. 2016), so the furnace stays exact at any roughness.
// - Dispersion: the kernel traces once per wavelength band (ior_at_wavelength below): three
//   bands (the spec's ior -/+ (ior - 1) 0.025 dispersion for R and B) at the split-sum presets,
//   spectral samples weighted by spectral_rgb at the Monte Carlo presets.
//
// The including kernel provides `vec3 scene_radiance(vec3 origin, vec3 dir)` (what a ray leaving
// the ball sees: backdrop or environment) and includes random.glsl and sampling.glsl.
#ifndef SWATCHD_TRANSMISSION_GLSL
#define SWATCHD_TRANSMISSION_GLSL

// Exact unpolarised Fresnel reflectance at an interface of relative index eta = n_t / n_i, for a
// ray arriving at cos_i >= 0 to the (micro)normal. 1 under total internal reflection. eta is
// clamped to [1e-15, 1e15] (F differs from its limit by < 1e-14 there), so eta^2 and 1/eta^2
// neither overflow nor flush to 0 in float, and no inf/inf or 0/0 can arise (ior = FLT_MAX).
float fresnel_dielectric(float cos_i, float eta) {
  eta = clamp(eta, 1e-15, 1e15);
  cos_i = clamp(cos_i, 0.0, 1.0);
  float sin2_i = max(1.0 - cos_i * cos_i, 0.0);
  float sin2_t = sin2_i / (eta * eta);
  if (sin2_t >= 1.0) return 1.0;
  float cos_t = sqrt(1.0 - sin2_t);
  float rs = (cos_i - eta * cos_t) / max(cos_i + eta * cos_t, 1e-30);
  float rp = (eta * cos_i - cos_t) / max(eta * cos_i + cos_t, 1e-30);
  return clamp(0.5 * (rs * rs + rp * rp), 0.0, 1.0);
}

// Refraction of direction d (pointing into the interface) about normal m (facing d: dot(d, m) < 0)
// with eta = n_i / n_t (clamped as in fresnel_dielectric). Returns false under total internal
// reflection.
bool refract_dir(vec3 d, vec3 m, float eta, out vec3 t) {
  eta = clamp(eta, 1e-15, 1e15);
  float c = clamp(-dot(d, m), 0.0, 1.0);
  float k = 1.0 - eta * eta * (1.0 - c * c);
  t = d;
  if (k < 0.0) return false;
  t = normalize(eta * d + (eta * c - sqrt(k)) * m);
  return true;
}

// A microfacet normal around `n` for a ray arriving along `d` (dot(d, n) < 0), or n itself when
// the interface is smooth.
vec3 interface_normal(vec3 d, vec3 n, float alpha, vec2 u) {
  if (alpha <= 0.0) return n;
  vec3 tx, ty;
  orthonormal_basis(n, tx, ty);
  vec3 wo = vec3(dot(-d, tx), dot(-d, ty), max(dot(-d, n), 1e-4));
  vec3 h = sample_ggx_vndf(normalize(wo), alpha, u);
  return normalize(tx * h.x + ty * h.y + n * h.z);
}

// Through a thin rough sheet: the reflection of d about microfacet m, mirrored through the
// sheet's plane (normal n, either orientation), which a smooth sheet (m = n) leaves equal to d.
// A sample the mirror would send back to d's side keeps d.
vec3 through_sheet(vec3 d, vec3 m, vec3 n, float alpha) {
  if (alpha <= 0.0) return d;
  vec3 r = reflect(d, m);
  vec3 t = r - 2.0 * dot(r, n) * n;
  return dot(t, n) * dot(d, n) > 0.0 ? t : d;
}

// KHR_materials_dispersion: n(lambda) = max(nd + (nd - 1) / Vd (523655 / lambda^2 - 1.5168), 1),
// Vd = 20 / dispersion, lambda in nm. dispersion = 0 gives nd.
float ior_at_wavelength(float nd, float dispersion, float lambda_nm) {
  float slope = (nd - 1.0) * dispersion / 20.0;  // (nd - 1) / Vd
  return max(nd + slope * (523655.0 / (lambda_nm * lambda_nm) - 1.5168), 1.0);
}

// Linear Rec.709 response of one wavelength (CIE 1931 observer, the multi-lobe fit of Wyman,
// Sloan & Shirley 2013), normalised so that a flat unit spectrum over [380, 730] nm integrates to
// (1, 1, 1): the mean of spectral_rgb(lambda) L over lambda uniform in that range is L for a
// wavelength-independent L. Components can be negative (outside the gamut).
float spectral_lobe(float x, float mu, float s1, float s2) {
  float t = (x - mu) / (x < mu ? s1 : s2);
  return exp(-0.5 * t * t);
}
vec3 spectral_rgb(float lambda) {
  float X = 1.056 * spectral_lobe(lambda, 599.8, 37.9, 31.0) + 0.362 * spectral_lobe(lambda, 442.0, 16.0, 26.7) -
            0.065 * spectral_lobe(lambda, 501.1, 20.4, 26.2);
  float Y = 0.821 * spectral_lobe(lambda, 568.8, 46.9, 40.5) + 0.286 * spectral_lobe(lambda, 530.9, 16.3, 31.1);
  float Z = 1.217 * spectral_lobe(lambda, 437.0, 11.8, 36.0) + 0.681 * spectral_lobe(lambda, 459.0, 26.0, 13.8);
  vec3 rgb = vec3(3.2406 * X - 1.5372 * Y - 0.4986 * Z, -0.9689 * X + 1.8758 * Y + 0.0415 * Z,
                  0.0557 * X - 0.2040 * Y + 1.0570 * Z);
  // Integrals of each channel over [380, 730] nm (midpoint rule, 1e5 steps), times 1/350.
  return rgb * (350.0 / vec3(128.36354, 101.54433, 97.050078));
}

// What light entering the ball at p (outward normal n, seen from direction v) brings to the
// eye, per unit entering energy, for interface index `ior` (>= 1, finite) and GGX `alpha`.
// `lost` returns the weight still inside after the last traced chord (the truncation).
vec3 trace_through_sphere(vec3 p, vec3 n, vec3 v, float ior, float alpha, vec3 sigma, int bounces,
                          inout Sampler rng, out vec3 lost) {
  vec3 d = -v;
  vec3 m = interface_normal(d, n, alpha, sample_2d(rng));
#if defined(FEATURE_VOLUME)
  vec3 inside;
  if (!refract_dir(d, m, 1.0 / ior, inside) || dot(inside, n) >= 0.0) refract_dir(d, n, 1.0 / ior, inside);
  d = inside;
#else
  d = through_sheet(d, m, n, alpha);
#endif
  vec3 weight = vec3(1.0);
  vec3 radiance = vec3(0.0);
  vec3 o = p;
  for (int k = 0; k < bounces; ++k) {
    float chord = max(-2.0 * dot(o, d), 0.0);  // |o| = 1: the far root of |o + t d| = 1
    vec3 q = o + chord * d;
    vec3 nq = normalize(q);                    // outward normal at the far side
#if defined(FEATURE_VOLUME)
    weight *= exp(-sigma * chord);             // sigma finite and >= 0, chord <= 2
#endif
    vec3 mi = interface_normal(d, -nq, alpha, sample_2d(rng));  // facing back into the ball
    float cos_i = -dot(d, mi);
#if defined(FEATURE_VOLUME)
    float f = fresnel_dielectric(cos_i, 1.0 / ior);  // ball (ior) -> outside (1)
    vec3 out_dir;
    if (f < 1.0 && refract_dir(d, mi, ior, out_dir)) {
      if (dot(out_dir, nq) <= 0.0) refract_dir(d, -nq, ior, out_dir);
      radiance += weight * (1.0 - f) * scene_radiance(q, out_dir);
    } else {
      f = 1.0;
    }
#else
    float f = fresnel_dielectric(cos_i, ior);  // the sheet, entered from inside the ball
#if defined(TRANSMISSION_FILTERED_EXIT)
    // The split-sum kernels (which define TRANSMISSION_FILTERED_EXIT and scene_radiance_lobe)
    // read the whole exit lobe instead of one sampled direction of it: through_sheet mirrors a
    // reflection about the microfacet through the sheet's plane, so the lobe is exactly a GGX
    // reflection lobe of the same roughness about d, which the prefiltered levels hold. Measured
    // (docs/quality.md, glass): thin-walled r0.2 at preview 8.72 -> 4.66 under studio.
    radiance += weight * (1.0 - f) * (alpha > 0.0 ? scene_radiance_lobe(q, d, sqrt(alpha))
                                                  : scene_radiance(q, d));
#else
    radiance += weight * (1.0 - f) * scene_radiance(q, through_sheet(d, mi, nq, alpha));
#endif
#endif
    weight *= f;
    vec3 r = reflect(d, mi);
    d = dot(r, nq) < 0.0 ? r : reflect(d, -nq);
    o = nq;  // back onto the sphere: no drift over many chords
    if (max3(weight) < 1e-6) break;  // what is left cannot change an 8-bit or fp16 pixel
  }
  lost = weight;
  return radiance;
}

#endif
