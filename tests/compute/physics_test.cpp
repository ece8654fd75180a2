// Physics the tests compute on their own, checked through the real renderer on lavapipe.
// Images are the linear (EXR-path) output; the `white` environment is the furnace: radiance 1
// in every direction, so a swatch pixel equals the directional albedo of the BRDF at that N.V.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "api/quality.hpp"
#include "tests/compute/literal_brdf.hpp"
#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

compute::RenderSettings furnace(int size, api::Model model) {
  return furnace_settings(size, model);
}

}  // namespace

TEST(Fresnel, CentreOfASmoothBlackDielectricReflectsExactlyF0) {
  const std::array<double, 5> iors = {1.0, 1.33, 1.5, 2.42, 0.0};
  std::vector<compute::SwatchJob> jobs;
  for (double ior : iors) jobs.push_back({plain_material(0, 0, 0), ior});
  const int size = 255;  // odd: the centre pixel's ray is the optical axis, N.V = 1
  for (api::Model model : {api::Model::Physical, api::Model::Gltf}) {
    auto r = render_or_die(jobs, furnace(size, model));
    ASSERT_EQ(r.linear.size(), iors.size());
    for (std::size_t i = 0; i < iors.size(); ++i) {
      const auto c = pixel(r.linear[i], size / 2, size / 2);
      EXPECT_NEAR(c.r, f0_of(iors[i]), 2e-6) << "ior " << iors[i];
      EXPECT_NEAR(c.g, f0_of(iors[i]), 2e-6);
      EXPECT_FLOAT_EQ(c.a, 1.0f);
    }
  }
}

TEST(Fresnel, RimOfASmoothDielectricIsBrighterThanItsCentre) {
  const int size = 255;
  auto r = render_or_die({{plain_material(0, 0, 0), 1.5}}, furnace(size, api::Model::Physical));
  const float centre = pixel(r.linear[0], size / 2, size / 2).r;
  // A pixel well inside the silhouette but at grazing incidence (N.V about 0.2).
  int x = size / 2;
  while (pixel_mu(x + 1, size / 2, size) > 0.2) ++x;
  ASSERT_GT(pixel_mu(x, size / 2, size), 0.15);
  const float rim = pixel(r.linear[0], x, size / 2).r;
  EXPECT_GT(rim, centre * 3) << "Schlick at N.V " << pixel_mu(x, size / 2, size);
  EXPECT_NEAR(rim, schlick(0.04, pixel_mu(x, size / 2, size)), 2e-3);
}

TEST(Fresnel, CentreReflectanceGrowsWithIor) {
  const std::array<double, 7> iors = {1.0, 1.0001, 1.33, 1.5, 2.42, 10, 0.0};
  std::vector<compute::SwatchJob> jobs;
  for (double ior : iors) jobs.push_back({plain_material(0, 0, 0), ior});
  auto r = render_or_die(jobs, furnace(63, api::Model::Physical));
  for (std::size_t i = 1; i < iors.size(); ++i)
    EXPECT_GT(pixel(r.linear[i], 31, 31).r, pixel(r.linear[i - 1], 31, 31).r)
        << iors[i - 1] << " -> " << iors[i];
}

// model=physical: energy is conserved by construction, so white returns 1 everywhere.
// Stated tolerance: 1e-4 (float arithmetic of the compensation terms).
TEST(Furnace, PhysicalWhiteDielectricAndMetalReturnOneAtEveryRoughness) {
  const std::array<float, 6> roughness = {0.0f, 0.05f, 0.25f, 0.5f, 0.75f, 1.0f};
  std::vector<compute::SwatchJob> jobs;
  for (float rgh : roughness) {
    jobs.push_back({plain_material(1, 0, rgh), 1.5});
    jobs.push_back({plain_material(1, 1, rgh), 1.5});
  }
  const int size = 96;
  auto r = render_or_die(jobs, furnace(size, api::Model::Physical));
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    double worst = 0;
    int covered = 0;
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const auto p = pixel(r.linear[j], x, y);
        if (p.a <= 0) continue;
        ++covered;
        for (float v : {p.r, p.g, p.b}) worst = std::max(worst, std::abs(v / p.a - 1.0));
      }
    EXPECT_GT(covered, size * size / 4);
    EXPECT_LT(worst, 1e-4) << (jobs[j].material.metallic ? "metal" : "dielectric") << " roughness "
                           << jobs[j].material.roughness;
  }
}

// model=gltf: Appendix B literally. Not energy conserving (white glows at the rim); the swatch
// must equal the albedo this test integrates itself. Tolerance 4e-3 covers the lookup table
// (2048 samples per texel, bilinear between 65 x 65 grid points).
TEST(Furnace, GltfModelMatchesTheNumericallyIntegratedLiteralBrdf) {
  const std::array<float, 4> roughness = {0.0f, 0.25f, 0.5f, 1.0f};
  std::vector<compute::SwatchJob> jobs;
  for (float rgh : roughness) {
    jobs.push_back({plain_material(1, 0, rgh), 1.5});
    jobs.push_back({plain_material(1, 1, rgh), 1.5});
  }
  const int size = 128;
  auto r = render_or_die(jobs, furnace(size, api::Model::Gltf));
  const int y = size / 2;
  for (std::size_t j = 0; j < jobs.size(); ++j) {
    const auto& m = jobs[j].material;
    double worst = 0;
    for (int x = size / 2; x < size; x += 6) {
      const double mu = pixel_mu(x, y, size);
      if (mu < 0.08) break;  // keep clear of the anti-aliased silhouette
      const double expected = gltf_albedo(mu, m.roughness, 1.0, m.metallic, 1.5);
      const auto p = pixel(r.linear[j], x, y);
      ASSERT_FLOAT_EQ(p.a, 1.0f);
      worst = std::max(worst, std::abs(p.r - expected));
      EXPECT_NEAR(p.r, expected, 4e-3)
          << (m.metallic ? "metal" : "dielectric") << " roughness " << m.roughness << " N.V " << mu;
    }
    std::printf("gltf model, %s roughness %.2f: worst |swatch - integral| = %.2e\n",
                m.metallic ? "metal" : "dielectric", m.roughness, worst);
  }
  // The literal model is not energy conserving: a smooth white dielectric exceeds 1 at the rim.
  EXPECT_GT(gltf_albedo(0.1, 0.0, 1.0, 0.0, 1.5), 1.3);
}

}  // namespace swatchd::test

namespace swatchd::test {

// The silhouette's anti-aliasing (aa 1, coverage.glsl): each pixel's alpha is the share of its
// box the sphere's image covers, here counted on a 64 x 64 grid of points per pixel against
// the silhouette circle (a sphere seen from its axis: radius tan(asin(1/4)) / tan(15 deg) of
// the half image), for the split sum and the deterministic Monte Carlo pass alike. The straight
// edge's exact box area holds to 1 % of the pixel (measured 0.0026: the circle's curvature over
// one pixel, and the grid's 1/64); clamp(R - d + 1/2), exact only for an edge along a pixel
// axis, is 0.043 off on the diagonals here (computed beside this test, not run).
TEST(Silhouette, EachPixelsAlphaIsTheShareOfItTheSphereCovers) {
  const int size = 48;
  const double radius = 0.5 * size * 0.25819888974716113 / 0.26794919243112270;
  std::vector<compute::SwatchJob> jobs = {{plain_material(1, 0, 0.5f), 1.5}};
  auto s = furnace_settings(size, api::Model::Physical);
  auto split = render_or_die(jobs, s);
  s.quality = *api::quality_preset("balanced");
  auto quadrature = render_or_die(jobs, s);
  const int grid = 64;
  double worst_split = 0, worst_quadrature = 0;
  int edge_pixels = 0;
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) {
      int inside = 0;
      for (int j = 0; j < grid; ++j)
        for (int i = 0; i < grid; ++i) {
          const double px = x + (i + 0.5) / grid - 0.5 * size,
                       py = y + (j + 0.5) / grid - 0.5 * size;
          inside += px * px + py * py < radius * radius;
        }
      const double share = double(inside) / (grid * grid);
      if (share > 0 && share < 1) ++edge_pixels;
      worst_split = std::max(worst_split, std::abs(pixel(split.linear[0], x, y).a - share));
      worst_quadrature =
          std::max(worst_quadrature, std::abs(pixel(quadrature.linear[0], x, y).a - share));
    }
  std::printf("%d edge pixels; alpha off by at most %.4f (split sum), %.4f (quadrature)\n",
              edge_pixels, worst_split, worst_quadrature);
  EXPECT_GT(edge_pixels, 100);
  EXPECT_LT(worst_split, 0.01);
  EXPECT_LT(worst_quadrature, 0.01);
}

}  // namespace swatchd::test
