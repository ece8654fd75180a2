// KHR_materials_anisotropy on the sphere: its own variant (a plain material never compiles it),
// strength 0 is the isotropic image bit for bit, the white furnace holds at every strength in
// Monte Carlo (model=physical), and the highlight is stretched along the anisotropy direction,
// which anisotropyRotation turns (in both integrators). Expected values are computed here from the
// scene geometry, not from the shaders.
#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "api/quality.hpp"
#include "compute/features.hpp"
#include "tests/compute/render_fixture.hpp"

namespace swatchd::test {
namespace {

using api::TextureSlot;
using compute::SwatchJob;

api::Material brushed(float metallic, float roughness, float strength, float rotation = 0) {
  api::Material m = plain_material(1.0f, metallic, roughness);
  m.anisotropy_strength = strength;
  m.anisotropy_rotation = rotation;
  return m;
}

api::Quality monte_carlo(int samples) {
  api::Quality q = *api::quality_preset("final");
  q.quadrature_tolerance = 0;  // Monte Carlo for every material (final takes the quadrature)
  q.samples = samples;
  q.target_error = 0;
  return q;
}

// A 1 x 1 linear texture of one texel.
compute::TextureImage texel(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  compute::TextureImage t;
  t.width = t.height = 1;
  t.rgba = {r, g, b, 255};
  return t;
}

// A black map with a bright block straight in front of the sphere (+Z, towards the camera, in
// the sample viewer's convention: u = 0.75, v = 0.5), so its mirror image is the image centre.
std::shared_ptr<compute::EnvironmentImage> spot_in_front() {
  constexpr int kW = 256, kH = 128, kCol = 192, kRow = 64, kR = 2;
  auto img = std::make_shared<compute::EnvironmentImage>();
  img->width = kW;
  img->height = kH;
  img->key = "test:anisotropy:spot";
  img->rgb.assign(std::size_t(kW) * kH * 3, 0.0f);
  for (int y = kRow - kR; y <= kRow + kR; ++y)
    for (int x = kCol - kR; x <= kCol + kR; ++x)
      for (int c = 0; c < 3; ++c) img->rgb[(std::size_t(y) * kW + x) * 3 + c] = 50.0f;
  return img;
}

// The highlight's second moments about its luminance-weighted centre: {xx, yy} in pixels^2.
std::array<double, 2> spread(const compute::LinearImage& img) {
  double w = 0, sx = 0, sy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = pixel(img, x, y);
      const double l = p.r + p.g + p.b;
      w += l, sx += l * x, sy += l * y;
    }
  const double cx = sx / w, cy = sy / w;
  double xx = 0, yy = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto p = pixel(img, x, y);
      const double l = p.r + p.g + p.b;
      xx += l * (x - cx) * (x - cx), yy += l * (y - cy) * (y - cy);
    }
  return {xx / w, yy / w};
}

}  // namespace

TEST(Anisotropy, HasItsOwnVariantThatPlainMaterialsDoNotCompile) {
  const api::Material plain = plain_material(0.8f, 1.0f, 0.3f);
  EXPECT_EQ(compute::feature_defines(SwatchJob{plain, 1.5}).count("FEATURE_ANISOTROPY"), 0u);
  EXPECT_EQ(compute::feature_key(compute::feature_defines(SwatchJob{plain, 1.5})), "");
  // Strength 0 (the texture multiplies it) is the isotropic lobe: no variant, no texture.
  api::Material none = brushed(1, 0.3f, 0.0f, 1.0f);
  none.texture(TextureSlot::Anisotropy).texture = 0;
  EXPECT_EQ(compute::feature_key(compute::feature_defines(SwatchJob{none, 1.5})), "");
  api::Material aniso = brushed(1, 0.3f, 0.5f);
  EXPECT_EQ(compute::feature_key(compute::feature_defines(SwatchJob{aniso, 1.5})),
            "FEATURE_ANISOTROPY");
  aniso.texture(TextureSlot::Anisotropy).texture = 0;
  EXPECT_EQ(compute::feature_key(compute::feature_defines(SwatchJob{aniso, 1.5})),
            "FEATURE_ANISOTROPY,TEXTURES,TEXTURE_ANISOTROPY");
  // Unlit draws no lobe at all.
  aniso.unlit = true;
  EXPECT_EQ(compute::feature_defines(SwatchJob{aniso, 1.5}).count("FEATURE_ANISOTROPY"), 0u);
  EXPECT_EQ(compute::all_feature_defines().count("FEATURE_ANISOTROPY"), 1u);
}

// Strength 0 renders the isotropic image exactly, in both integrators: with the extension's
// strength at 0 (no variant), and inside the anisotropy variant where a texture's blue channel
// takes the strength to 0. Each renders alone (Monte Carlo seeds its samples by job index). The
// anisotropy variant reads the map, never the environment table (whose smoother levels carry the
// view's lobe at grazing view, env_table.comp), so it is compared with the isotropic image read
// from the map too.
TEST(Anisotropy, StrengthZeroIsTheIsotropicImageExactly) {
  api::Material iso = plain_material(0.9f, 1.0f, 0.25f);
  api::Material zero = brushed(1.0f, 0.25f, 0.0f, 0.8f);
  zero.base_color = iso.base_color;
  api::Material blue_zero = brushed(1.0f, 0.25f, 1.0f, 0.8f);
  blue_zero.base_color = iso.base_color;
  blue_zero.texture(TextureSlot::Anisotropy).texture = 0;
  for (const bool mc : {false, true}) {
    SCOPED_TRACE(mc ? "Monte Carlo" : "split sum");
    std::vector<compute::RenderResult> out;
    for (const api::Material& m : {iso, zero, blue_zero, iso}) {
      compute::RenderBatch batch{{{m, 1.5}}, {}, {texel(255, 128, 0)}};
      batch.settings.size = 32;
      batch.settings.environment = "sky";
      batch.settings.want_display = false;
      batch.settings.environment_table = out.size() < 3;  // the last: iso from the map
      if (mc) batch.settings.quality = monte_carlo(64);
      auto r = shared_renderer().render(batch);
      ASSERT_TRUE(r.ok()) << r.error().detail;
      ASSERT_EQ(r->linear.size(), 1u);
      out.push_back(std::move(*r));
    }
    EXPECT_EQ(out[1].linear[0].rgba, out[0].linear[0].rgba);
    EXPECT_EQ(out[2].linear[0].rgba, out[3].linear[0].rgba);
    ASSERT_EQ(out[2].variants.size(), 1u);
    EXPECT_EQ(out[2].variants[0], "FEATURE_ANISOTROPY,TEXTURES,TEXTURE_ANISOTROPY");
  }
}

// Physical model under `white`: a white metal and a white dielectric return 1 at strengths 0,
// 0.5 and 1 and several roughnesses, within the isotropic furnace's tolerance. In Monte Carlo the
// stretched lobe loses up to ~45% of its energy to single scattering at strength 1 (measured
// offline), and the multiple-scattering lobe and the diffuse base must get exactly that back; the
// split sum keeps the table's isotropic albedo, so it holds there by construction.
TEST(Anisotropy, PhysicalFurnaceReturnsOneAtEveryStrength) {
  const int size = 32;
  std::vector<SwatchJob> jobs;
  for (float strength : {0.0f, 0.5f, 1.0f})
    for (float roughness : {0.0f, 0.3f, 0.7f})
      for (float metallic : {0.0f, 1.0f})
        jobs.push_back({brushed(metallic, roughness, strength, 0.7f), 1.5});
  for (const bool mc : {false, true}) {
    SCOPED_TRACE(mc ? "Monte Carlo" : "split sum");
    auto settings = furnace_settings(size, api::Model::Physical);
    if (mc) settings.quality = monte_carlo(1024);
    auto r = render_or_die(jobs, settings);
    ASSERT_EQ(r.linear.size(), jobs.size());
    for (std::size_t j = 0; j < jobs.size(); ++j) {
      double sum = 0;
      int n = 0;
      for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
          if (const auto p = pixel(r.linear[j], x, y); p.a > 0.5) {
            sum += p.r / p.a;
            ++n;
          }
      const auto& m = jobs[j].material;
      std::printf("[ furnace ] %s strength %.1f roughness %.1f metallic %.0f: mean %.5f\n",
                  mc ? "Monte Carlo" : "split sum", m.anisotropy_strength, m.roughness, m.metallic,
                  sum / n);
      EXPECT_NEAR(sum / n, 1.0, 2e-3) << "strength " << m.anisotropy_strength << " roughness "
                                      << m.roughness << " metallic " << m.metallic;
    }
  }
}

// A bright spot in front of a brushed metal ball: its highlight is long along the anisotropy
// direction, the sphere's tangent (east: horizontal at the centre) at rotation 0, and turns
// vertical at rotation pi/2 (counter-clockwise from the tangent towards the bitangent, north),
// or when the texture's rg points north ((0.5, 1) -> (0, 1) in [-1, 1]).
TEST(Anisotropy, TheHighlightsLongAxisFollowsTheRotation) {
  constexpr int kSize = 64;
  api::Material north = brushed(1, 0.2f, 0.8f, 0.0f);
  north.texture(TextureSlot::Anisotropy).texture = 0;
  for (const bool mc : {false, true}) {
    SCOPED_TRACE(mc ? "Monte Carlo" : "split sum");
    compute::RenderBatch batch{{{plain_material(1, 1, 0.2f), 1.5},
                                {brushed(1, 0.2f, 0.8f, 0.0f), 1.5},
                                {brushed(1, 0.2f, 0.8f, float(M_PI / 2)), 1.5},
                                {north, 1.5}},
                               {},
                               {texel(128, 255, 255)}};
    compute::RenderSettings& s = batch.settings;
    s.size = kSize;
    s.custom_environment = spot_in_front();
    s.background.kind = api::Background::Kind::Transparent;
    s.want_display = false;
    if (mc) s.quality = monte_carlo(256);
    s.quality.env_width = 256;  // level 0 is the map itself
    auto r = shared_renderer().render(batch);
    ASSERT_TRUE(r.ok()) << r.error().detail;
    ASSERT_EQ(r->linear.size(), 4u);
    const auto iso = spread(r->linear[0]), along = spread(r->linear[1]),
               turned = spread(r->linear[2]), textured = spread(r->linear[3]);
    std::printf(
        "[ highlight ] %s: isotropic xx %.2f yy %.2f; rotation 0 xx %.2f yy %.2f; rotation 90 xx "
        "%.2f yy %.2f; texture north xx %.2f yy %.2f\n",
        mc ? "Monte Carlo" : "split sum", iso[0], iso[1], along[0], along[1], turned[0], turned[1],
        textured[0], textured[1]);
    EXPECT_NEAR(iso[0] / iso[1], 1.0, 0.15);    // round without anisotropy
    EXPECT_GT(along[0], 2.0 * along[1]);        // horizontal
    EXPECT_GT(turned[1], 2.0 * turned[0]);      // vertical
    EXPECT_GT(textured[1], 2.0 * textured[0]);  // vertical
  }
}

}  // namespace swatchd::test
