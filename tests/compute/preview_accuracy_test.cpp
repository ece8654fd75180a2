// The preview rung (split sum) against what a pixel integrates: a mirror ball under a map with
// a known answer per pixel, and the error against Monte Carlo on the materials whose lookups the
// pixel footprint and the lobe's bend toward the normal changed (docs/quality.md).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "api/quality.hpp"
#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

// Radiance 1 within 60 degrees of +Y, 0 elsewhere: a mirror ball's pixel is the share of its
// reflected rays within that cap (the cap's edge is a texel boundary of the map).
std::shared_ptr<compute::EnvironmentImage> cap_map() {
  auto img = std::make_shared<compute::EnvironmentImage>();
  img->width = 480;
  img->height = 240;
  img->key = "test:preview:cap";
  img->rgb.assign(std::size_t(img->width) * img->height * 3, 0.0f);
  for (int y = 0; y < img->height / 3; ++y)
    for (int x = 0; x < img->width * 3; ++x) img->rgb[std::size_t(y) * img->width * 3 + x] = 1.0f;
  return img;
}

// The share of pixel (x, y)'s rays (k x k over the pixel) that meet the sphere and reflect into
// the cap, over those that meet it; -1 when some miss (a silhouette pixel).
double upward_share(int x, int y, int size, int k) {
  const double t = std::tan(15.0 * M_PI / 180.0);
  int up = 0;
  for (int j = 0; j < k; ++j)
    for (int i = 0; i < k; ++i) {
      double d[3] = {(2 * (x + (i + 0.5) / k) / size - 1) * t,
                     (1 - 2 * (y + (j + 0.5) / k) / size) * t, -1};
      const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (double& c : d) c /= len;
      const double b = 4 * d[2], disc = b * b - 15;
      if (disc <= 0) return -1;
      const double s = -b - std::sqrt(disc);
      const double p[3] = {s * d[0], s * d[1], 4 + s * d[2]};  // = the normal
      const double dn = d[0] * p[0] + d[1] * p[1] + d[2] * p[2];
      up += d[1] - 2 * dn * p[1] > 0.5;
    }
  return double(up) / (k * k);
}

struct MirrorErrors {
  double all = 0,
         edge = 0;  // RMSE over fully covered pixels, and over those the cap's edge crosses
};

MirrorErrors mirror_errors(bool table) {
  constexpr int kSize = 48;
  compute::RenderSettings s;
  s.size = kSize;
  s.custom_environment = cap_map();
  s.background.kind = api::Background::Kind::Transparent;
  s.want_display = false;
  s.environment_table = table;
  s.quality.env_width = 480;
  const auto r = render_or_die({{plain_material(1.0f, 1.0f, 0.0f), 1.5}}, s);
  MirrorErrors e;
  if (r.linear.size() != 1) return {1, 1};
  double sum = 0, sum_edge = 0;
  int n = 0, n_edge = 0;
  for (int y = 0; y < kSize; ++y)
    for (int x = 0; x < kSize; ++x) {
      const double want = upward_share(x, y, kSize, 32);
      const Rgba got = pixel(r.linear[0], x, y);
      if (want < 0 || got.a < 0.999f) continue;
      const double d = got.g / got.a - want;
      sum += d * d, ++n;
      if (want > 0.02 && want < 0.98) sum_edge += d * d, ++n_edge;
    }
  e.all = std::sqrt(sum / std::max(n, 1));
  e.edge = std::sqrt(sum_edge / std::max(n_edge, 1));
  return e;
}

// Point-sampling the mirror direction at the pixel centre (the lookup before the footprint)
// measured 0.201 over the pixels the cap's edge crosses and 0.040 over all; with the table's
// 4 x 4 rays 0.025 and 0.005.
TEST(PreviewAccuracy, AMirrorBallWithTheTableIntegratesEachPixelsReflections) {
  const MirrorErrors e = mirror_errors(true);
  EXPECT_LT(e.edge, 0.06) << "over the pixels the cap's edge crosses";
  EXPECT_LT(e.all, 0.012);
}

// Without the table (materials that perturb the normal) one box-filtered read stands for the
// pixel's reflections: coarser than the table's rays (measured 0.107 and 0.021), still half the
// point sample's error.
TEST(PreviewAccuracy, AMirrorBallWithoutTheTableBoxFiltersEachPixelsReflections) {
  const MirrorErrors e = mirror_errors(false);
  EXPECT_LT(e.edge, 0.15) << "over the pixels the cap's edge crosses";
  EXPECT_LT(e.all, 0.03);
}

// 8-bit RMSE over the pixels either image covers (background black), as bench_quality measures.
double rmse8(const compute::DisplayImage& a, const compute::DisplayImage& b) {
  double s = 0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.rgba.size() / 4; ++i) {
    if (a.rgba[i * 4 + 3] == 0 && b.rgba[i * 4 + 3] == 0) continue;
    for (int c = 0; c < 3; ++c) s += std::pow(double(a.rgba[i * 4 + c]) - b.rgba[i * 4 + c], 2);
    ++n;
  }
  return std::sqrt(s / (3.0 * std::max<std::size_t>(n, 1)));
}

// Under studio at 64 x 64 (model=physical), against Monte Carlo (1024 samples, the final rung's
// integrator: it shares no lookup with the split sum). Before the footprint and the bend,
// bench_quality measured 6.31 (gold r0), 9.25 (gold r1) and 6.31/255 (black r0.05, Fresnel
// one) against the reference; after, 1.13, 2.53 and 1.31 (this test: 0.97, 2.27, 1.19). Gold
// r0.3, whose error is at grazing view: 5.25 before the view's lobe (env_table.comp), 3.70 after
// (this test: 4.61 before, 3.28 with the lobe alone).
TEST(PreviewAccuracy, PreviewIsNearMonteCarloOnSmoothAndRoughMetalsUnderStudio) {
  api::Material gold_r0 = plain_material(1.0f, 1.0f, 0.0f), gold_r1 = gold_r0;
  gold_r0.base_color = gold_r1.base_color = {1.0f, 0.77f, 0.34f, 1.0f};
  gold_r1.roughness = 1.0f;
  api::Material gold_r03 = gold_r0;
  gold_r03.roughness = 0.3f;
  const std::vector<compute::SwatchJob> jobs{
      {gold_r0, 1.5}, {gold_r1, 1.5}, {plain_material(0.02f, 0.0f, 0.05f), 0.0}, {gold_r03, 1.5}};
  compute::RenderSettings s;
  s.size = 64;
  s.background.kind = api::Background::Kind::Color;
  s.background.srgb = {0, 0, 0};
  s.want_linear = false;
  s.quality = *api::quality_preset("preview");
  const auto preview = render_or_die(jobs, s);
  s.quality = *api::quality_preset("final");
  s.quality.quadrature_tolerance = 0;  // Monte Carlo for every material
  s.quality.samples = 1024;
  s.quality.target_error = 0;
  const auto mc = render_or_die(jobs, s);
  ASSERT_EQ(preview.display.size(), jobs.size());
  ASSERT_EQ(mc.display.size(), jobs.size());
  const char* names[] = {"gold r0", "gold r1", "black r0.05 Fresnel one", "gold r0.3"};
  const double bounds[] = {3.5, 3.5, 3.5, 4.0};
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    EXPECT_LT(rmse8(preview.display[j], mc.display[j]), bounds[j]) << names[j];
  }
}

// The split sum and Monte Carlo of `job` at 64 x 64 under studio, black around the sphere:
// the 8-bit RMSE between them (Monte Carlo: 1024 samples, the final rung's integrator).
double preview_vs_monte_carlo(const compute::SwatchJob& job, api::Model model) {
  compute::RenderSettings s;
  s.size = 64;
  s.model = model;
  s.background.kind = api::Background::Kind::Color;
  s.background.srgb = {0, 0, 0};
  s.want_linear = false;
  s.quality = *api::quality_preset("preview");
  const auto preview = render_or_die({job}, s);
  s.quality = *api::quality_preset("final");
  s.quality.quadrature_tolerance = 0;  // Monte Carlo for every material
  s.quality.samples = 1024;
  s.quality.target_error = 0;
  const auto mc = render_or_die({job}, s);
  return rmse8(preview.display.at(0), mc.display.at(0));
}

// model=gltf has no multiple-scattering term to hide the rough levels' weighting: with N.L
// weights (narrower than the lobe's G1) gold r1 came out 2.3/255 too dark at the centre and
// 5.94 in all against the reference (docs/quality.md, "The rough levels"); this test measured
// 5.18 with N.L weights and 2.83 with the D G1 sum.
TEST(PreviewAccuracy, ARoughMetalUnderTheGltfModelIsNearMonteCarlo) {
  api::Material gold_r1 = plain_material(1.0f, 1.0f, 1.0f);
  gold_r1.base_color = {1.0f, 0.77f, 0.34f, 1.0f};
  EXPECT_LT(preview_vs_monte_carlo({gold_r1, 1.5}, api::Model::Gltf), 4.0);
}

// A thin-walled rough sheet's exit lobe is a GGX reflection lobe mirrored through the sheet, so
// the split sum reads it whole from the prefiltered levels (transmission.glsl) instead of the
// 16 sampled directions it was noisy with: this test measured 8.13 before and 4.34 after.
TEST(PreviewAccuracy, ThinWalledRoughGlassIsNearMonteCarlo) {
  api::Material sheet = plain_material(1.0f, 0.0f, 0.2f);
  sheet.transmission = 1.0f;
  EXPECT_LT(preview_vs_monte_carlo({sheet, 1.5}, api::Model::Physical), 6.0);
}

}  // namespace
}  // namespace swatchd::test
