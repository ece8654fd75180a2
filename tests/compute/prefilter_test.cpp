// compute/environment's specular prefilter (prefilter.comp): the host's table of a level's GGX
// samples is well formed, and the prefiltered levels of a map with a closed-form answer (a
// radiance linear in the direction) match it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "compute/environment.hpp"
#include "compute/gpu_types.hpp"
#include "tests/compute/probe_device.hpp"

namespace swatchd::compute {
namespace {

constexpr int kRecords = 16;  // the source's level records before the table (prefilter.comp)

EnvironmentImage linear_map(int width) {
  // Radiance 1 + d.y (texel centre's direction; equirect.glsl: v = 0 is +Y).
  EnvironmentImage img;
  img.width = width;
  img.height = width / 2;
  img.key = "test:prefilter:linear";
  img.rgb.resize(std::size_t(img.width) * img.height * 3);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c)
        img.rgb[(std::size_t(y) * img.width + x) * 3 + c] =
            float(1.0 + std::cos(M_PI * (y + 0.5) / img.height));
  return img;
}

TEST(Prefilter, ASampleTableIsGroupedByLevelAndNormalised) {
  const MipChain chain = build_mip_chain(linear_map(256), 256);
  const int count = int(chain.levels.size());
  for (float roughness : {0.2f, 0.6f, 1.0f}) {
    const std::vector<float> t = prefilter_sample_table(chain, roughness, 256);
    ASSERT_GE(t.size(), 4u);
    EXPECT_EQ(int(t[0]), count);
    const int groups = int(t[1]);
    ASSERT_GT(groups, 0);
    int next = kRecords + 1 + groups, last_level = -1;
    double weight = 0;
    for (int g = 0; g < groups; ++g) {
      const float* gr = &t[std::size_t(1 + g) * 4];
      const int level = int(gr[0]), first = int(gr[1]), end = int(gr[2]);
      EXPECT_EQ(first, next) << "groups follow each other";
      EXPECT_LT(first, end);
      EXPECT_GT(level, last_level) << "sorted, each level once";
      EXPECT_LT(level, count);
      last_level = level, next = end;
      for (int i = first; i < end; ++i) {
        const float* s = &t[std::size_t(i - kRecords) * 4];
        EXPECT_NEAR(s[0] * s[0] + s[1] * s[1] + s[2] * s[2], 1.0, 1e-5);
        EXPECT_GT(s[2], 0.0f) << "above the horizon";
        weight += s[2];
      }
    }
    EXPECT_EQ(std::size_t(next - kRecords) * 4, t.size());
    EXPECT_NEAR(weight * t[2], 1.0, 1e-5) << "1 / the summed weight";
  }
}

// Further from the lobe's axis a sample's density is lower, so its level is coarser: never finer
// than one further out by more than the dithering's one level, and the tail reads coarse levels.
TEST(Prefilter, SamplesFurtherFromTheAxisReadCoarserLevels) {
  const MipChain chain = build_mip_chain(linear_map(512), 512);
  const std::vector<float> t = prefilter_sample_table(chain, 0.4f, 1024);
  std::vector<std::pair<float, int>> z_level;  // (N.L, level)
  for (int g = 0; g < int(t[1]); ++g) {
    const float* gr = &t[std::size_t(1 + g) * 4];
    for (int i = int(gr[1]); i < int(gr[2]); ++i)
      z_level.push_back({t[std::size_t(i - kRecords) * 4 + 2], int(gr[0])});
  }
  std::sort(z_level.begin(), z_level.end());  // furthest from the axis first
  int finest_further = z_level.front().second;
  for (const auto& [z, level] : z_level) {
    EXPECT_LE(level, finest_further + 1) << "N.L " << z;
    finest_further = std::min(finest_further, level);
  }
  EXPECT_GE(z_level.front().second, z_level.back().second + 2) << "the tail reads coarser levels";
}

// With radiance 1 + d.y, a level prefiltered about n is 1 + n.y mu, mu the weighted mean of N.L
// over its lobe at V = N: weights D(h) N.L over L for a sampled level, D(h) G1(L) for a summed
// one (roughness > kExactPrefilterRoughness). Integrated here over the half-vector's angle.
double weighted_mean_cos(double alpha, bool summed) {
  const int steps = 200000;
  double num = 0, den = 0;
  for (int i = 0; i < steps; ++i) {
    const double th = (i + 0.5) / steps * (M_PI / 4);  // N.L = cos 2 th > 0
    const double c = std::cos(th), a2 = alpha * alpha, d = c * c * (a2 - 1) + 1;
    const double nl = std::cos(2 * th);
    const double g1 = 2 * nl / (nl + std::sqrt(a2 + (1 - a2) * nl * nl));
    const double w = a2 / (M_PI * d * d) * c * std::sin(th) * (summed ? g1 : nl);
    num += w * std::cos(2 * th);
    den += w;
  }
  return num / den;
}

TEST(Prefilter, LevelsOfALinearMapMatchTheClosedForm) {
  PrefilterSettings p;
  p.max_base_width = 256;
  p.specular_levels = 6;
  p.samples = 1024;
  p.irradiance_width = 16;
  auto env = prefilter_environment(probe_device(), linear_map(256), p);
  ASSERT_TRUE(env) << env.error().detail;
  const auto* layout = env->layout->as<GpuEnvLayout>();
  const float* texels = env->texels->as<float>();
  for (int level = 1; level < 6; ++level) {
    const double r = level / 5.0, mu = weighted_mean_cos(r * r, r > kExactPrefilterRoughness);
    const auto l = layout->spec[level];
    double worst = 0;
    for (int y = 0; y < l[2]; ++y)
      for (int x = 0; x < l[1]; x += 3) {
        const double ny = std::cos(M_PI * (y + 0.5) / l[2]);
        const double got = texels[(std::size_t(l[0]) + std::size_t(y) * l[1] + x) * 4];
        worst = std::max(worst, std::abs(got - (1 + ny * mu)));
      }
    // The map is linear in d.y within each texel only to O(texel^2), 1024 samples leave a
    // quadrature error and a summed level's mip is coarse: all well below 1 % of the radiance
    // (which is 0 to 2).
    EXPECT_LT(worst, 0.01) << "level " << level << ", mu " << mu;
  }
}

// A sun of one texel of a 256 x 128 map, away from its coarse texel's centre: the irradiance
// level (16 x 8 here, summed over the 16 x 8 mip, 22.5-degree texels) is (1/pi) L Omega
// max(0, n.d) wherever the sun is well above n's horizon, exactly as the map holds it. The sum
// with the cosine at the coarse texel's centre was first order in the texel (docs/quality.md:
// 3.3/255 on every dielectric under qwantani): this test measured its worst at 7.5 % of the
// largest value, and 1.5 % with the texels' vector solid angles.
TEST(Prefilter, TheIrradianceOfASmallSunDoesNotDependOnTheMip) {
  EnvironmentImage img;
  img.width = 256;
  img.height = 128;
  img.key = "test:prefilter:sun";
  img.rgb.assign(std::size_t(img.width) * img.height * 3, 0.0f);
  const int sx = 181, sy = 37;  // inside coarse texel (11, 2), off its centre
  const double radiance = 1000.0;
  for (int c = 0; c < 3; ++c) img.rgb[(std::size_t(sy) * img.width + sx) * 3 + c] = float(radiance);
  PrefilterSettings p;
  p.max_base_width = 256;
  p.specular_levels = 2;
  p.samples = 16;
  p.irradiance_width = 16;
  auto env = prefilter_environment(probe_device(), img, p);
  ASSERT_TRUE(env) << env.error().detail;
  const auto l = env->layout->as<GpuEnvLayout>()->irradiance;
  ASSERT_EQ(l[1], 16);
  const float* texels = env->texels->as<float>();
  auto direction = [](double u, double v) {
    const double phi = (u - 0.5) * 2 * M_PI, theta = v * M_PI;
    return std::array<double, 3>{std::sin(theta) * std::sin(phi), std::cos(theta),
                                 -std::sin(theta) * std::cos(phi)};
  };
  const auto sun = direction((sx + 0.5) / img.width, (sy + 0.5) / img.height);
  const double omega = (2 * M_PI / img.width) *
                       (std::cos(M_PI * sy / img.height) - std::cos(M_PI * (sy + 1) / img.height));
  double worst = 0, peak = 0;
  int checked = 0;
  for (int y = 0; y < l[2]; ++y)
    for (int x = 0; x < l[1]; ++x) {
      const auto n = direction((x + 0.5) / l[1], (y + 0.5) / l[2]);
      const double cos_sun = n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2];
      if (cos_sun < 0.3) continue;  // the sun's coarse texel wholly above n's horizon
      const double want = radiance * omega * cos_sun / M_PI;
      const double got = texels[(std::size_t(l[0]) + std::size_t(y) * l[1] + x) * 4];
      worst = std::max(worst, std::abs(got - want));
      peak = std::max(peak, want);
      ++checked;
    }
  ASSERT_GT(checked, 20);
  // What is left: the normalisation by the summed n.A, approximate over the horizon's texels.
  EXPECT_LT(worst, 0.03 * peak) << "worst " << worst << " of " << peak;
}

}  // namespace
}  // namespace swatchd::compute
