// The layers around the base (clearcoat, sheen, iridescence) and the shader variants: checked
// against quantities computed here (the coat's fixed f0 of 0.04, white furnaces), and the
// variant cache's behaviour (one kernel per feature set, reused).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "compute/features.hpp"
#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

using compute::SwatchJob;

// Every fully covered pixel of a white furnace render, per channel.
template <class F>
void for_covered(const compute::LinearImage& img, F f) {
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgba p = pixel(img, x, y);
      if (p.a < 1.0f) continue;
      f(x, y, p);
    }
}

TEST(Clearcoat, WhiteFurnaceStaysOneInBothIntegrators) {
  // Split sum lights the coat from the prefiltered map; Monte Carlo integrates the coat's own
  // GGX lobe (its visible normals + the environment, MIS). Under white light either gives the
  // coat's directional albedo, so the furnace holds (Monte Carlo: within 4 standard errors).
  for (api::Integrator integrator : {api::Integrator::SplitSum, api::Integrator::MonteCarlo}) {
    compute::RenderSettings s = furnace_settings(32, api::Model::Physical);
    s.quality.integrator = integrator;
    s.quality.samples = 256;
    for (float coat_roughness : {0.0f, 0.3f, 0.5f, 1.0f}) {
      api::Material m = plain_material(1.0f, 0.0f, 0.5f);
      m.clearcoat = 1.0f;
      m.clearcoat_roughness = coat_roughness;
      auto r = render_or_die({SwatchJob{m, 1.5}}, s);
      ASSERT_EQ(r.linear.size(), 1u);
      const float tolerance = 2e-3f + 4 * float(r.std_error_max);
      for_covered(r.linear[0], [&](int x, int y, const Rgba& p) {
        ASSERT_NEAR(p.g, 1.0f, tolerance) << x << "," << y << " coat roughness " << coat_roughness;
      });
    }
  }
}

TEST(Clearcoat, MonteCarloAgreesWithTheSplitSumOnASmoothCoat) {
  // On a black ior-1 base under the studio map both integrators see the coat's mirror direction
  // exactly: the centre agrees within 2%.
  compute::RenderSettings studio;
  studio.size = 33;
  studio.want_display = false;
  compute::RenderSettings studio_mc = studio;
  studio_mc.quality.integrator = api::Integrator::MonteCarlo;
  studio_mc.quality.samples = 256;
  api::Material black = plain_material(0.0f, 0.0f, 0.0f);
  black.clearcoat = 1.0f;
  auto split = render_or_die({SwatchJob{black, 1.0}}, studio);
  auto mc = render_or_die({SwatchJob{black, 1.0}}, studio_mc);
  ASSERT_EQ(split.linear.size(), 1u);
  ASSERT_EQ(mc.linear.size(), 1u);
  const Rgba a = pixel(split.linear[0], 16, 16), b = pixel(mc.linear[0], 16, 16);
  EXPECT_NEAR(b.g, a.g, 0.02 * a.g + 1e-4);
}

TEST(Clearcoat, HasItsOwnIorOf15NotTheMaterials) {
  // A black base at ior 1 reflects nothing; a smooth coat over it reflects its own f0 = 0.04 at
  // normal incidence under uniform white light, whatever the material's IOR.
  compute::RenderSettings s = furnace_settings(65, api::Model::Physical);
  for (double ior : {1.0, 2.42}) {
    api::Material m = plain_material(0.0f, 0.0f, 0.0f);
    m.clearcoat = 1.0f;
    auto r = render_or_die({SwatchJob{m, ior}}, s);
    ASSERT_EQ(r.linear.size(), 1u);
    const Rgba c = pixel(r.linear[0], 32, 32);
    const double f0 = std::pow((ior - 1) / (ior + 1), 2);
    // coat + (1 - coat) base: 0.04 + 0.96 f0 (both smooth at N.V = 1).
    EXPECT_NEAR(c.g, 0.04 + 0.96 * f0, 1e-3) << "ior " << ior;
  }
}

TEST(Clearcoat, GltfModelUsesTheSpecsFresnelWeight) {
  // model=gltf: coated = base (1 - cc Fc) + cc coat, Fc = 0.04 + 0.96 (1 - N.V)^5. At the centre
  // of a black ior-1 ball under white light: 0.04.
  compute::RenderSettings s = furnace_settings(65, api::Model::Gltf);
  api::Material m = plain_material(0.0f, 0.0f, 0.0f);
  m.clearcoat = 0.5f;
  auto r = render_or_die({SwatchJob{m, 1.0}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  EXPECT_NEAR(pixel(r.linear[0], 32, 32).g, 0.5 * 0.04, 1e-3);
}

TEST(Sheen, WhiteFurnaceStaysOneAndSheenShowsAtTheRim) {
  compute::RenderSettings s = furnace_settings(64, api::Model::Physical);
  api::Material m = plain_material(1.0f, 0.0f, 0.8f);
  m.sheen_color = {1, 1, 1};
  m.sheen_roughness = 0.3f;
  auto r = render_or_die({SwatchJob{m, 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 1u);
  for_covered(r.linear[0],
              [&](int x, int y, const Rgba& p) { ASSERT_NEAR(p.g, 1.0f, 2e-3f) << x << "," << y; });
  // On a black base the sheen alone: brighter at grazing angles than at the centre.
  m.base_color = {0, 0, 0, 1};
  compute::RenderSettings env = furnace_settings(64, api::Model::Physical);
  auto dark = render_or_die({SwatchJob{m, 1.0}}, env);
  ASSERT_EQ(dark.linear.size(), 1u);
  const float centre = pixel(dark.linear[0], 32, 32).g;
  float rim = 0;
  for (int x = 2; x < 10; ++x)
    rim = std::max(rim, pixel(dark.linear[0], x, 32).g * (pixel(dark.linear[0], x, 32).a >= 1.0f));
  EXPECT_GT(rim, 2 * centre);
}

TEST(Iridescence, ZeroThicknessIsNoFilmAndAFilmColoursTheReflection) {
  compute::RenderSettings s = furnace_settings(65, api::Model::Physical);
  api::Material plain = plain_material(0.0f, 0.0f, 0.2f);
  api::Material none = plain;
  none.iridescence = 1.0f;
  none.iridescence_thickness_max = 0.0f;  // no film: the feature is off
  api::Material film = plain;
  film.iridescence = 1.0f;
  film.iridescence_ior = 1.3f;
  film.iridescence_thickness_max = 400.0f;
  EXPECT_EQ(compute::feature_defines(SwatchJob{none, 1.5}).count("FEATURE_IRIDESCENCE"), 0u);
  auto r = render_or_die({SwatchJob{plain, 1.5}, SwatchJob{none, 1.5}, SwatchJob{film, 1.5}}, s);
  ASSERT_EQ(r.linear.size(), 3u);
  EXPECT_EQ(r.linear[0].rgba, r.linear[1].rgba);
  const Rgba c = pixel(r.linear[2], 32, 32);
  const Rgba p = pixel(r.linear[0], 32, 32);
  // The plain black dielectric is grey (f0 = 0.04); the 400 nm film is not.
  EXPECT_NEAR(p.r, p.b, 1e-5f);
  EXPECT_GT(std::max({c.r, c.g, c.b}) - std::min({c.r, c.g, c.b}), 0.01f);
  for (float v : {c.r, c.g, c.b}) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f + 1e-3f);
  }
}

TEST(LayerExtremes, CoatSheenAndFilmStayFiniteAndBounded) {
  // Every layer at its extremes, on dielectric and metal bases, at ior 0, 1 and 1e8, in both
  // integrators, under `white`: finite, >= 0, and no more than 1 plus what a coloured film may add
  // (its Fresnel is capped at 1 per channel) and Monte Carlo noise.
  std::vector<SwatchJob> jobs;
  for (double ior : {0.0, 1.0, 1e8})
    for (float metallic : {0.0f, 1.0f})
      for (float r : {0.0f, 1e-6f, 1.0f}) {
        api::Material m = plain_material(1.0f, metallic, r);
        m.clearcoat = 1.0f;
        m.clearcoat_roughness = r;
        m.sheen_color = {1, 1, 1};
        m.sheen_roughness = r;
        m.iridescence = 1.0f;
        m.iridescence_ior = r > 0.5f ? 1e8f : 1.0f;
        m.iridescence_thickness_max = r > 0.5f ? 1e6f : 1e-6f;
        jobs.push_back({m, ior});
      }
  for (api::Integrator integrator : {api::Integrator::SplitSum, api::Integrator::MonteCarlo}) {
    compute::RenderSettings s = furnace_settings(24, api::Model::Physical);
    s.quality.integrator = integrator;
    s.quality.samples = 128;
    auto r = render_or_die(jobs, s);
    ASSERT_EQ(r.linear.size(), jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j)
      expect_finite_within(r.linear[j], integrator == api::Integrator::SplitSum ? 1.01f : 1.15f,
                           "job " + std::to_string(j));
  }
}

TEST(Variants, FeatureSetsSelectKernelsAndTheCacheReusesThem) {
  compute::RenderSettings s = furnace_settings(16, api::Model::Physical);
  s.tonemap = api::Tonemap::None;
  api::Material plain = plain_material(0.5f, 0.0f, 0.5f);
  api::Material coat = plain;
  coat.clearcoat = 1.0f;
  api::Material coat2 = plain;
  coat2.clearcoat = 0.25f;
  coat2.clearcoat_roughness = 0.7f;
  api::Material glass = plain;
  glass.transmission = 1.0f;
  // The same feature set, whatever the factors.
  EXPECT_EQ(compute::feature_defines(SwatchJob{coat, 1.5}),
            compute::feature_defines(SwatchJob{coat2, 1.5}));
  EXPECT_NE(compute::feature_defines(SwatchJob{plain, 1.5}),
            compute::feature_defines(SwatchJob{coat, 1.5}));
  // Transmission is off where nothing can be transmitted: a metal, or the ior = 0 mode.
  api::Material metal_glass = glass;
  metal_glass.metallic = 1.0f;
  EXPECT_EQ(compute::feature_defines(SwatchJob{metal_glass, 1.5}).count("FEATURE_TRANSMISSION"),
            0u);
  EXPECT_EQ(compute::feature_defines(SwatchJob{glass, 0.0}).count("FEATURE_TRANSMISSION"), 0u);
  EXPECT_EQ(compute::feature_defines(SwatchJob{glass, 1.5}).count("FEATURE_TRANSMISSION"), 1u);

  // A batch of mixed materials is grouped by variant, in job order on the way out.
  s.quality.seed = 777;  // a different seed does not change split sum, but keep the test's own
  auto first =
      render_or_die({SwatchJob{coat, 1.5}, SwatchJob{plain, 1.5}, SwatchJob{coat2, 1.5}}, s);
  ASSERT_EQ(first.variants.size(), 2u);
  EXPECT_EQ(first.variants[0], "");
  EXPECT_EQ(first.variants[1], "FEATURE_CLEARCOAT");
  // Job order is kept: the plain swatch equals a plain render alone.
  auto alone = render_or_die({SwatchJob{plain, 1.5}}, s);
  ASSERT_EQ(first.linear.size(), 3u);
  EXPECT_EQ(first.linear[1].rgba, alone.linear[0].rgba);
  EXPECT_NE(first.linear[0].rgba, alone.linear[0].rgba);
  // Rendering the same feature sets again compiles nothing.
  auto again = render_or_die({SwatchJob{coat2, 1.5}, SwatchJob{plain, 1.5}}, s);
  EXPECT_EQ(again.variants_compiled, 0);
  // A new feature set compiles exactly one kernel (a combination no other test uses, so the
  // count holds when the whole binary runs in one process).
  glass.sheen_color = {0.2f, 0.2f, 0.2f};
  glass.iridescence = 0.5f;
  glass.clearcoat = 0.5f;
  auto with_glass = render_or_die({SwatchJob{glass, 1.5}, SwatchJob{plain, 1.5}}, s);
  EXPECT_EQ(with_glass.variants_compiled, 1);
  EXPECT_EQ(with_glass.variants.size(), 2u);
}

}  // namespace
}  // namespace swatchd::test
