// Directional albedo of both material models under uniform radiance 1 (the `white` furnace),
// computed by the tests themselves by numerical integration of the literal BRDF, for any grey
// material (base colour, metallic, roughness, f0, specular weight). The integration idea of
// tests/compute/physics_test.cpp (a deterministic midpoint grid, in double), factored into three
// integrals per (N.V, roughness) so that one table serves every material:
//   a  = mean over the GGX lobe of (1 - s) G2/G1,  b = mean of s G2/G1,  s = (1 - V.H)^5
//        (Schlick: E_spec = f0 a + f90 b),
//   dd = the Schlick weight s averaged over a cosine lobe (the literal glTF diffuse weight
//        1 - F(V.H) integrates to 1 - f0 (1 - dd) - f90 dd).
// Tables are on the renderer's lookup-table grid: N.V = i / 64 (i = 0 is evaluated at 1e-4, as
// the renderer does), so a renderer value, bilinear between grid points, lies within the
// min / max of the reference at the grid points that bracket it (plus the lookup table's own
// sampling error).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <mutex>
#include <vector>

namespace swatchd::test::albedo {

inline constexpr int kGrid = 65;  // = the renderer's kLutSize
inline double grid_mu(int i) {
  return std::max(double(i) / (kGrid - 1), 1e-4);
}

struct Integrals {
  double a = 0, b = 0, dd = 0;
};

inline double schlick_weight(double c) {
  return std::pow(std::clamp(1 - c, 0.0, 1.0), 5);
}

// The cosine-lobe mean of the Schlick weight at N.V = mu (independent of roughness).
inline double diffuse_schlick_mean(double mu, int n) {
  const double vx = std::sqrt(1 - mu * mu), vz = mu;
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double u = (i + 0.5) / n;
    const double r = std::sqrt(u), lz = std::sqrt(1 - u);
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * M_PI * (j + 0.5) / n;
      const double hx = vx + r * std::cos(phi), hy = r * std::sin(phi), hz = vz + lz;
      const double vh = (vx * hx + vz * hz) / std::sqrt(hx * hx + hy * hy + hz * hz);
      sum += schlick_weight(vh);
    }
  }
  return sum / (double(n) * n);
}

// (a, b) of the GGX lobe at N.V = mu: the mean of F G2/G1 over the distribution of visible
// normals, on an n x n midpoint grid of Heitz's 2018 sampling map ("Sampling the GGX
// Distribution of Visible Normals", JCGT 7(4); the renderer uses Dupuy & Benyoub's spherical
// caps instead, so the two share no code). The weight G2/G1 is bounded and vanishes at the
// horizon, so the grid converges at grazing N.V too (a half-vector CDF grid does not: at N.V
// 1e-4 it is still 1.5% low with 640^2 points). Roughness 0 is the mirror exactly (H = N).
inline Integrals specular_integrals(double mu, double roughness, int n) {
  Integrals out;
  if (roughness == 0) {
    out.b = schlick_weight(mu);
    out.a = 1 - out.b;
    return out;
  }
  const double alpha = roughness * roughness;
  const double vx = std::sqrt(1 - mu * mu), vz = mu;  // V in the x-z plane, N = +z
  // The hemisphere configuration: V stretched by alpha (Heitz 2018, listing 1).
  double hx = alpha * vx, hz = vz;
  const double hl = std::sqrt(hx * hx + hz * hz);
  hx /= hl, hz /= hl;
  // T1 = (0, 1, 0) (V has no y), T2 = Vh x T1 = (-hz, 0, hx).
  const double s = 0.5 * (1 + hz);
  for (int i = 0; i < n; ++i) {
    const double r = std::sqrt((i + 0.5) / n);
    for (int j = 0; j < n; ++j) {
      const double phi = 2 * M_PI * (j + 0.5) / n;
      const double t1 = r * std::cos(phi);
      const double t2 = (1 - s) * std::sqrt(std::max(1 - t1 * t1, 0.0)) + s * r * std::sin(phi);
      const double t3 = std::sqrt(std::max(1 - t1 * t1 - t2 * t2, 0.0));
      // Nh = t1 T1 + t2 T2 + t3 Vh, then unstretched.
      double nx = alpha * (-t2 * hz + t3 * hx), ny = alpha * t1,
             nz = std::max(t2 * hx + t3 * hz, 0.0);
      const double nl = std::sqrt(nx * nx + ny * ny + nz * nz);
      if (nl == 0) continue;
      nx /= nl, ny /= nl, nz /= nl;
      const double vh = vx * nx + vz * nz;
      if (vh <= 0) continue;
      const double lz = 2 * vh * nz - vz;
      if (lz <= 0) continue;
      const double a2 = alpha * alpha;
      const double av = std::sqrt(mu * mu + a2 * (1 - mu * mu)),
                   al = std::sqrt(lz * lz + a2 * (1 - lz * lz));
      const double w = lz * (mu + av) / (lz * av + mu * al);  // G2 / G1(V), height-correlated
      const double sw = schlick_weight(vh);
      out.a += (1 - sw) * w;
      out.b += sw * w;
    }
  }
  out.a /= double(n) * n;
  out.b /= double(n) * n;
  return out;
}

struct Table {
  std::array<Integrals, kGrid> at;
  double e_avg = 0;  // 2 Int E(mu) mu dmu, E = a + b (trapezoid over the grid, as the renderer)
};

// The table of one roughness, computed once per process (n x n points per integral).
inline const Table& table(double roughness, int n = 160) {
  static std::mutex mutex;
  static std::map<double, Table> cache;
  static std::array<double, kGrid> dd{};
  static bool dd_done = false;
  std::lock_guard<std::mutex> lock(mutex);
  if (!dd_done) {
    for (int i = 0; i < kGrid; ++i) dd[i] = diffuse_schlick_mean(grid_mu(i), n);
    dd_done = true;
  }
  auto it = cache.find(roughness);
  if (it != cache.end()) return it->second;
  Table t;
  for (int i = 0; i < kGrid; ++i) {
    t.at[i] = specular_integrals(grid_mu(i), roughness, n);
    t.at[i].dd = dd[i];
  }
  for (int i = 0; i + 1 < kGrid; ++i) {
    const double m0 = double(i) / (kGrid - 1), m1 = double(i + 1) / (kGrid - 1);
    t.e_avg +=
        0.5 * ((t.at[i].a + t.at[i].b) * m0 + (t.at[i + 1].a + t.at[i + 1].b) * m1) * (m1 - m0);
  }
  t.e_avg = std::min(2 * t.e_avg, 1.0);
  return cache.emplace(roughness, t).first->second;
}

// A grey material as both models see it (every channel equal).
struct Grey {
  double base = 1, metallic = 0, roughness = 0.5;
  double f0 = 0.04;   // dielectric min(f0_ior * specularColor, 1), before the specular weight
  double weight = 1;  // specularFactor
};

// model=gltf (Appendix B + KHR_materials_specular, single scattering): the furnace value.
inline double gltf_albedo(const Grey& m, const Integrals& in) {
  const double spec_d = m.weight * (m.f0 * in.a + in.b);
  const double diffuse_w = std::max(1 - m.weight * (m.f0 * (1 - in.dd) + in.dd), 0.0);
  const double dielectric = spec_d + diffuse_w * m.base;
  const double metal = m.base * in.a + in.b;
  return m.metallic * metal + (1 - m.metallic) * dielectric;
}

// Kulla-Conty Fresnel of the multiple-scattering lobe: F_avg E_avg / (1 - F_avg (1 - E_avg)).
inline double ms_fresnel(double f_avg, double e_avg) {
  return f_avg * e_avg / (1 - f_avg * (1 - e_avg));
}

// model=physical (single scattering + Kulla-Conty multiple scattering + albedo-scaled diffuse,
// compute/shaders/material.glsl): the furnace value. For base colour 1 it is exactly 1 for any
// other parameter (the identity the renderer is built on).
inline double physical_albedo(const Grey& m, const Integrals& in, double e_avg) {
  const double e_ms = 1 - (in.a + in.b);
  const double e_d = m.weight * (m.f0 * in.a + in.b) +
                     ms_fresnel(m.weight * (m.f0 + (1 - m.f0) / 21), e_avg) * e_ms;
  const double dielectric = e_d + std::max(1 - e_d, 0.0) * m.base;
  const double metal = m.base * in.a + in.b + ms_fresnel(m.base + (1 - m.base) / 21, e_avg) * e_ms;
  return m.metallic * metal + (1 - m.metallic) * dielectric;
}

// The roughness values whose tables bracket what the renderer evaluates for `roughness`: the
// value itself and the two lookup-table rows it is interpolated between.
inline std::vector<double> roughness_bracket(double roughness) {
  const double g = std::clamp(roughness, 0.0, 1.0) * (kGrid - 1);
  std::vector<double> r = {roughness, std::floor(g) / (kGrid - 1), std::ceil(g) / (kGrid - 1)};
  std::sort(r.begin(), r.end());
  r.erase(std::unique(r.begin(), r.end()), r.end());
  return r;
}

// Per grid point i, the min and max of a model's furnace value over the roughness bracket.
struct Envelope {
  std::array<double, kGrid> lo{}, hi{};
  double max_hi = 0;  // over every N.V
  // min / max over grid points [i0, i1].
  std::pair<double, double> range(int i0, int i1) const {
    double l = lo[i0], h = hi[i0];
    for (int i = i0 + 1; i <= i1; ++i) l = std::min(l, lo[i]), h = std::max(h, hi[i]);
    return {l, h};
  }
};

enum class Model { Physical, Gltf };

inline Envelope envelope(const Grey& m, Model model) {
  Envelope e;
  e.lo.fill(1e300);
  e.hi.fill(-1e300);
  for (double r : roughness_bracket(m.roughness)) {
    const Table& t = table(r);
    for (int i = 0; i < kGrid; ++i) {
      const double v =
          model == Model::Gltf ? gltf_albedo(m, t.at[i]) : physical_albedo(m, t.at[i], t.e_avg);
      e.lo[i] = std::min(e.lo[i], v);
      e.hi[i] = std::max(e.hi[i], v);
    }
  }
  for (double h : e.hi) e.max_hi = std::max(e.max_hi, h);
  return e;
}

}  // namespace swatchd::test::albedo
