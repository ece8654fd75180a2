// The literal glTF 2.0 BRDF (Appendix B, with KHR_materials_ior) integrated numerically, so
// tests can check the renderer against numbers it did not compute itself.
#pragma once

#include <cmath>

namespace swatchd::test {

inline double f0_of(double ior) {
  return ior == 0 ? 1.0 : std::pow((ior - 1) / (ior + 1), 2);
}

// ---- The literal glTF BRDF, integrated numerically (independent of the shader's method) ----

inline double schlick(double f0, double c) {
  return f0 + (1 - f0) * std::pow(1 - c, 5);
}

// Smith height-correlated visibility V = G2 / (4 N.L N.V) of Appendix B.
inline double visibility(double nl, double nv, double a) {
  const double a2 = a * a;
  const double gv = nl * std::sqrt(nv * nv * (1 - a2) + a2);
  const double gl = nv * std::sqrt(nl * nl * (1 - a2) + a2);
  return gv + gl > 0 ? 0.5 / (gv + gl) : 0;
}

// Directional albedo at N.V = mu of Appendix B's material under uniform radiance 1:
// metal = conductor_fresnel(baseColor, specular_brdf); dielectric = fresnel_mix(ior, diffuse,
// specular). Midpoint rule over a grid in the GGX half-vector CDF (specular) and in the cosine
// CDF (diffuse), n x n points each.
inline double gltf_albedo(double mu, double roughness, double base, double metallic, double ior,
                          int n = 400) {
  const double f0_d = f0_of(ior);
  const double a = roughness * roughness;
  const double sv = std::sqrt(1 - mu * mu);
  const double vx = sv, vz = mu;  // V in the x-z plane, N = +z
  double spec_d = 0, spec_m = 0, diffuse = 0;
  if (roughness == 0) {  // a mirror: the lobe is a delta, H = N
    spec_d = schlick(f0_d, mu);
    spec_m = schlick(base, mu);
  } else {
    for (int i = 0; i < n; ++i) {
      const double u = (i + 0.5) / n;
      const double tan2 = a * a * u / (1 - u);  // GGX: P(tan^2 theta_h < t) = t / (a^2 + t)
      const double ch = 1 / std::sqrt(1 + tan2), shh = std::sqrt(1 - ch * ch);
      for (int j = 0; j < n; ++j) {
        const double phi = 2 * M_PI * (j + 0.5) / n;
        const double hx = shh * std::cos(phi), hz = ch;  // h.y does not enter: V has no y
        const double vh = vx * hx + vz * hz;
        if (vh <= 0) continue;
        const double lz = 2 * vh * hz - vz;
        if (lz <= 0) continue;
        // Integrand f cos dL over the measure D(h) cos(theta_h) dh: F V cos_l 4 (v.h) / cos_h.
        const double w = visibility(lz, mu, a) * lz * 4 * vh / ch;
        spec_d += schlick(f0_d, vh) * w;
        spec_m += schlick(base, vh) * w;
      }
    }
    spec_d /= double(n) * n;
    spec_m /= double(n) * n;
  }
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    const double r = std::sqrt(u), lz = std::sqrt(1 - u);
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * M_PI * (j + 0.5) / n;
      const double lx = r * std::cos(phi), ly = r * std::sin(phi);
      double hx = vx + lx, hy = ly, hz = vz + lz;
      const double len = std::sqrt(hx * hx + hy * hy + hz * hz);
      const double vh = (vx * hx + vz * hz) / len;
      diffuse += 1 - schlick(f0_d, vh);  // measure cos/pi dL: mean of the weight
    }
  }
  diffuse = diffuse / (double(n) * n) * base;
  return metallic * spec_m + (1 - metallic) * (spec_d + diffuse);
}

}  // namespace swatchd::test
