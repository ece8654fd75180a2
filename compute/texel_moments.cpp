#include "compute/texel_moments.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace swatchd::compute {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Int d dOmega over texel (x, y) of a w x h equirect level, in closed form:
// d = (sin t sin p, cos t, -sin t cos p), dOmega = sin t dt dp.
class TexelVectors {
 public:
  TexelVectors(int w, int h) : px_(w), pz_(w), ss_(h), c_(h), dp_(2 * kPi / w) {
    for (int x = 0; x < w; ++x) {
      const double p0 = (double(x) / w - 0.5) * 2 * kPi, p1 = (double(x + 1) / w - 0.5) * 2 * kPi;
      px_[x] = std::cos(p0) - std::cos(p1);     // Int sin p dp
      pz_[x] = -(std::sin(p1) - std::sin(p0));  // -Int cos p dp
    }
    for (int y = 0; y < h; ++y) {
      const double t0 = kPi * y / h, t1 = kPi * (y + 1) / h;
      ss_[y] = 0.5 * (t1 - t0) - 0.25 * (std::sin(2 * t1) - std::sin(2 * t0));    // Int sin^2 t dt
      c_[y] = 0.5 * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0));  // Int cos t sin t
    }
  }
  void at(int x, int y, double out[3]) const {
    out[0] = ss_[y] * px_[x], out[1] = c_[y] * dp_, out[2] = ss_[y] * pz_[x];
  }

 private:
  std::vector<double> px_, pz_, ss_, c_;
  double dp_;
};

}  // namespace

// Solid angle of texel row y of an equirect map of height h, per texel of a w-wide row.
double row_solid_angle(int y, int w, int h) {
  return (2.0 * kPi / w) * (std::cos(kPi * y / h) - std::cos(kPi * (y + 1) / h));
}

// For each texel of chain level `source`, what prefilter.comp's irradiance (mode 1) sums: per
// colour channel the radiance-weighted vector solid angle of the level-0 texels inside it,
// V_c = Sum L_c Int d dOmega, and the plain one, A = Sum Int d dOmega, as three texels
// (V_r, A.x), (V_g, A.y), (V_b, A.z). Over a texel wholly above the horizon of n,
// Int L max(0, n.d) dOmega is then exactly n.V for a map constant over each level-0 texel,
// wherever a small sun lies inside the coarse texel: a sum with the cosine taken at the
// coarse texel's centre converged only to first order in its size (docs/quality.md). The
// integrals over a texel are in closed form: d = (sin t sin p, cos t, -sin t cos p),
// dOmega = sin t dt dp.
std::vector<float> irradiance_moments(const MipChain& chain, int source) {
  const int w0 = chain.levels[0][1], h0 = chain.levels[0][2];
  const int ws = chain.levels[source][1], hs = chain.levels[source][2];
  std::vector<double> acc(std::size_t(ws) * hs * 12, 0.0);
  const TexelVectors tv(w0, h0);
  for (int y = 0; y < h0; ++y) {
    const int cy = std::min(hs - 1, y * hs / h0);
    for (int x = 0; x < w0; ++x) {
      double a[3];
      tv.at(x, y, a);
      const float* l =
          &chain.texels[(std::size_t(chain.levels[0][0]) + std::size_t(y) * w0 + x) * 4];
      double* o = &acc[(std::size_t(cy) * ws + std::min(ws - 1, x * ws / w0)) * 12];
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < 3; ++k) o[c * 4 + k] += double(l[c]) * a[k];
        o[c * 4 + 3] += a[c];
      }
    }
  }
  return std::vector<float>(acc.begin(), acc.end());
}

// For each level of the chain, per texel (c, Omega): c the radiance-weighted (by
// luminance) centroid direction of the level-0 texels inside it, normalised (the geometric one
// where the texel is black), and Omega its solid angle: what the quadrature integrator reads
// (swatch_mc.comp, shade_quadrature), which sums f(v, c) L Omega over texels. Where a small
// sun lies inside a coarse texel, c is its direction: the sum is then exact to first order
// wherever the lobe varies smoothly over the texel. Levels nest as build_mip_chain halves them
// (fx = w / w', a leftover odd row or column dropped); the integrals over a level-0 texel are in
// closed form as in irradiance_moments.
std::vector<std::vector<float>> mip_centroids(const MipChain& chain) {
  const int w0 = chain.levels[0][1], h0 = chain.levels[0][2];
  // Per texel of the current level: luminance-weighted vector, geometric vector, solid angle.
  struct Sums {
    double lum[3] = {0, 0, 0}, geo[3] = {0, 0, 0}, omega = 0;
  };
  std::vector<Sums> cur(std::size_t(w0) * h0);
  const TexelVectors tv(w0, h0);
  for (int y = 0; y < h0; ++y) {
    const double omega = row_solid_angle(y, w0, h0);
    for (int x = 0; x < w0; ++x) {
      const float* l =
          &chain.texels[(std::size_t(chain.levels[0][0]) + std::size_t(y) * w0 + x) * 4];
      const double lum = 0.2126 * l[0] + 0.7152 * l[1] + 0.0722 * l[2];
      double a[3];
      tv.at(x, y, a);
      Sums& s = cur[std::size_t(y) * w0 + x];
      for (int k = 0; k < 3; ++k) s.geo[k] = a[k], s.lum[k] = lum * a[k];
      s.omega = omega;
    }
  }
  std::vector<std::vector<float>> out(chain.levels.size());
  int w = w0, h = h0;
  for (std::size_t i = 0; i < chain.levels.size(); ++i) {
    const int nw = chain.levels[i][1], nh = chain.levels[i][2];
    const int fx = w / nw, fy = h / nh;
    std::vector<Sums> next(std::size_t(nw) * nh);
    for (int y = 0; y < nh * fy; ++y)
      for (int x = 0; x < nw * fx; ++x) {
        const Sums& s = cur[std::size_t(y) * w + x];
        Sums& d = next[std::size_t(y / fy) * nw + x / fx];
        for (int k = 0; k < 3; ++k) d.lum[k] += s.lum[k], d.geo[k] += s.geo[k];
        d.omega += s.omega;
      }
    std::vector<float>& o = out[i];
    o.resize(next.size() * 4);
    for (std::size_t t = 0; t < next.size(); ++t) {
      const Sums& s = next[t];
      const double ll = std::sqrt(s.lum[0] * s.lum[0] + s.lum[1] * s.lum[1] + s.lum[2] * s.lum[2]);
      const double lg = std::sqrt(s.geo[0] * s.geo[0] + s.geo[1] * s.geo[1] + s.geo[2] * s.geo[2]);
      const double* v = ll > 1e-30 ? s.lum : s.geo;
      const double len = ll > 1e-30 ? ll : std::max(lg, 1e-30);
      for (int k = 0; k < 3; ++k) o[t * 4 + k] = float(v[k] / len);
      o[t * 4 + 3] = float(s.omega);
    }
    cur = std::move(next);
    w = nw, h = nh;
  }
  return out;
}

}  // namespace swatchd::compute
