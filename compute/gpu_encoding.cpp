#include "compute/gpu_encoding.hpp"

#include <algorithm>
#include <cmath>

namespace swatchd::compute {
namespace {

float finite_or(float v, float fallback, float hi) {
  return std::isfinite(v) ? std::clamp(v, 0.0f, hi) : fallback;
}

}  // namespace

GpuMaterial to_gpu(const SwatchJob& job) {
  const api::Material& m = job.material;
  GpuMaterial g{};
  for (int i = 0; i < 4; ++i) g.base_color[i] = finite_or(m.base_color[i], 0, 1);
  const float strength = finite_or(m.emissive_strength, 0, 1e30f);
  for (int i = 0; i < 3; ++i)
    g.emissive[i] = std::min(finite_or(m.emissive[i], 0, 1) * strength, 1e30f);
  for (int i = 0; i < 3; ++i) g.specular[i] = finite_or(m.specular_color[i], 0, 1e30f);
  g.specular[3] = finite_or(m.specular, 0, 1);
  g.params[0] = finite_or(m.metallic, 0, 1);
  g.params[1] = finite_or(m.roughness, 0, 1);
  // f0 and 1/ior are computed in double from the exact IOR: see api::dielectric_f0.
  g.params[2] = float(api::dielectric_f0(job.ior));
  g.params[3] = job.ior == api::kInfiniteIorMode ? 0.0f : float(1.0 / job.ior);
  g.flags[0] = (job.ior == api::kInfiniteIorMode ? kMaterialIorInfinite : 0u) |
               (m.unlit ? kMaterialUnlit : 0u);
  g.transmission = {finite_or(m.transmission, 0, 1), finite_or(m.thickness, 0, 1e30f),
                    finite_or(m.dispersion, 0, 1e30f),
                    job.ior == api::kInfiniteIorMode ? 0.0f : float(std::min(job.ior, 1e30))};
  // Beer-Lambert: sigma = -ln(c) / d, in double, finite (c = 0 absorbs everything: 1e30 per
  // unit length; d = +inf absorbs nothing), so sigma * chord is never inf * 0.
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(double(m.attenuation_color[i]), 0.0, 1.0);
    const double d = m.attenuation_distance;
    double sigma = 0;
    if (!(d > 0))
      sigma = 0;
    else if (c <= 0)
      sigma = 1e30;
    else if (std::isfinite(d))
      sigma = -std::log(c) / d;
    g.attenuation[i] = float(std::min(sigma, 1e30));
  }
  g.clearcoat = {finite_or(m.clearcoat, 0, 1), finite_or(m.clearcoat_roughness, 0, 1), 0, 0};
  // iridescence.w is the film thickness the shader uses: the maximum, unless a thickness texture
  // mixes min..max per texel (the extension's rule).
  g.iridescence = {finite_or(m.iridescence, 0, 1), finite_or(m.iridescence_ior, 1, 1e30f),
                   finite_or(m.iridescence_thickness_min, 0, 1e30f),
                   finite_or(m.iridescence_thickness_max, 0, 1e30f)};
  g.sheen = {finite_or(m.sheen_color[0], 0, 1), finite_or(m.sheen_color[1], 0, 1),
             finite_or(m.sheen_color[2], 0, 1), finite_or(m.sheen_roughness, 0, 1)};
  // The rotation's cosine and sine in double, exact at 0 (no rotation: the tangent itself).
  const double rot = std::isfinite(m.anisotropy_rotation) ? double(m.anisotropy_rotation) : 0.0;
  g.anisotropy = {finite_or(m.anisotropy_strength, 0, 1), float(std::cos(rot)),
                  float(std::sin(rot)), 0};
  return g;
}

std::array<float, 4> environment_frame(const RenderSettings& s) {
  const bool from_file = s.custom_environment != nullptr || s.environment_file.has_value();
  // In degrees, reduced to [0, 360) exactly (fmod is exact), so that a quarter turn is exact.
  double turn = std::fmod((from_file ? 90.0 : 0.0) - s.environment_rotation, 360.0);
  if (turn < 0) turn += 360.0;
  if (turn >= 360.0) turn = 0.0;
  static constexpr double kQuarter[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  double c = 0, sn = 0;
  if (std::fmod(turn, 90.0) == 0.0) {
    c = kQuarter[int(turn / 90.0)][0];
    sn = kQuarter[int(turn / 90.0)][1];
  } else {
    const double r = turn * (3.14159265358979323846 / 180.0);
    c = std::cos(r);
    sn = std::sin(r);
  }
  return {float(c), float(sn), 0.0f, 0.0f};
}

std::int32_t background_code(const api::Background& b) {
  switch (b.kind) {
    case api::Background::Kind::Checker:
      return 0;
    case api::Background::Kind::Environment:
      return 1;
    case api::Background::Kind::Pattern:
      return 3;
    default:
      return 2;  // transparent or a colour: a matte composited after tone mapping
  }
}

std::int32_t tonemap_code(api::Tonemap t) {
  return t == api::Tonemap::PbrNeutral ? 0 : t == api::Tonemap::Aces ? 1 : 2;
}

std::int32_t matte_code(const api::Background& b) {
  return b.kind == api::Background::Kind::Transparent ? 1
         : b.kind == api::Background::Kind::Color     ? 2
                                                      : 0;
}

}  // namespace swatchd::compute
