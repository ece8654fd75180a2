// compute/environment_table: plain swatches read the environment at their pixels from one
// shared table (env_table.comp) and give exactly the images of swatches that look it up
// themselves; the tables are kept per environment, size and turn, within their budget.
#include "compute/environment_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "compute/environment_cache.hpp"
#include "compute/gpu_encoding.hpp"
#include "tests/compute/probe_device.hpp"
#include "tests/compute/render_fixture.hpp"

namespace swatchd::compute {
namespace {

// Materials whose variants read the table (every feature that keeps the normal), and one that
// does not (anisotropy), in one batch.
std::vector<SwatchJob> mixed_jobs() {
  std::vector<SwatchJob> jobs;
  for (float roughness : {0.0f, 0.13f, 0.5f, 0.77f, 1.0f})
    for (float metallic : {0.0f, 1.0f})
      jobs.push_back({test::plain_material(0.7f, metallic, roughness), 1.5});
  jobs.push_back({test::plain_material(0.7f, 0.0f, 0.3f), 0.0});  // infinite IOR
  api::Material coat = test::plain_material(0.5f, 0.0f, 0.6f);
  coat.clearcoat = 1;
  coat.clearcoat_roughness = 0.35f;
  api::Material sheen = test::plain_material(0.5f, 0.0f, 0.4f);
  sheen.sheen_color = {0.8f, 0.6f, 0.4f};
  sheen.sheen_roughness = 0.5f;
  api::Material glass = test::plain_material(1.0f, 0.0f, 0.25f);
  glass.transmission = 1;
  api::Material film = test::plain_material(0.5f, 1.0f, 0.2f);
  film.iridescence = 1;
  api::Material brushed = test::plain_material(0.8f, 1.0f, 0.4f);
  brushed.anisotropy_strength = 0.6f;
  for (const api::Material& m : {coat, sheen, glass, film, brushed}) jobs.push_back({m, 1.5});
  return jobs;
}

// Mean absolute difference relative to the mean, over one image's rgb.
template <class Image>
double relative_difference(const Image& a, const Image& b) {
  double diff = 0, sum = 0;
  for (std::size_t i = 0; i < a.rgba.size(); ++i) {
    if (i % 4 == 3) continue;
    diff += std::abs(double(a.rgba[i]) - double(b.rgba[i]));
    sum += std::abs(double(b.rgba[i]));
  }
  return sum > 0 ? diff / sum : diff;
}

// Bit-identical for the materials whose lookups only reach levels of roughness >= 0.6: the table
// stores the same reads. The others differ by design, so they only agree closely: the table's
// mirror entry integrates the pixel's reflections over 4 x 4 rays (env_table.comp), the direct
// lookup box-filters one read (env_mirror_footprint); and at grazing view the table scales the
// levels of roughness <= 0.45 by the view's lobe (view_lobe_ratio), which the direct lookup
// does not (up to 3.6 % of a whole image: infinite IOR r0.3, draft lighting).
void expect_same_with_and_without_table(RenderSettings s) {
  RenderBatch batch;
  batch.jobs = mixed_jobs();
  batch.settings = s;
  batch.settings.environment_table = false;
  auto looked_up = test::shared_renderer().render(batch);
  ASSERT_TRUE(looked_up) << looked_up.error().detail;
  batch.settings.environment_table = true;
  auto tabled = test::shared_renderer().render(batch);
  ASSERT_TRUE(tabled) << tabled.error().detail;
  ASSERT_EQ(looked_up->linear.size(), tabled->linear.size());
  ASSERT_EQ(looked_up->display.size(), tabled->display.size());
  int close = 0;
  for (std::size_t j = 0; j < batch.jobs.size(); ++j) {
    const api::Material& m = batch.jobs[j].material;
    // The brushed metal's variant reads the map either way (anisotropy moves the lobe).
    const bool identical =
        (m.roughness >= 0.6f && (m.clearcoat == 0 || m.clearcoat_roughness >= 0.6f)) ||
        m.anisotropy_strength > 0;
    if (!identical) {
      ++close;
      if (j < tabled->linear.size()) {
        EXPECT_LT(relative_difference(looked_up->linear[j], tabled->linear[j]), 0.05)
            << "job " << j;
      }
      if (j < tabled->display.size()) {
        EXPECT_LT(relative_difference(looked_up->display[j], tabled->display[j]), 0.05)
            << "job " << j;
      }
      continue;
    }
    if (j < tabled->display.size()) {
      EXPECT_EQ(std::memcmp(looked_up->display[j].rgba.data(), tabled->display[j].rgba.data(),
                            tabled->display[j].rgba.size()),
                0)
          << "job " << j;
    }
    if (j < tabled->linear.size()) {  // -0 and NaN included
      EXPECT_EQ(std::memcmp(looked_up->linear[j].rgba.data(), tabled->linear[j].rgba.data(),
                            tabled->linear[j].rgba.size() * sizeof(float)),
                0)
          << "job " << j;
    }
  }
  EXPECT_EQ(close, 11);  // roughness 0, 0.13, 0.5 (both), infinite IOR, coat, sheen, glass, film
}

TEST(EnvironmentTable, LinearPixelsOfRoughLobesAreBitIdenticalWithAndWithoutTheTable) {
  RenderSettings s;
  s.size = 48;
  s.want_display = true;
  s.want_linear = true;  // the linear kernel, then the tone-map pass
  s.environment_rotation = 37;
  expect_same_with_and_without_table(s);
}

TEST(EnvironmentTable, DisplayPixelsOfRoughLobesAreBitIdenticalWithAndWithoutTheTable) {
  RenderSettings s;
  s.size = 64;
  s.want_linear = false;  // the fused display kernel, as every PNG request
  s.background.kind = api::Background::Kind::Environment;
  expect_same_with_and_without_table(s);
}

TEST(EnvironmentTable, DraftLightingOfRoughLobesIsBitIdenticalWithAndWithoutTheTable) {
  RenderSettings s;
  s.size = 40;
  s.want_linear = true;
  s.quality = *api::quality_preset("preview");
  s.quality.lighting = api::Lighting::Draft;
  s.quality.aa = 1;
  expect_same_with_and_without_table(s);
}

PrefilterSettings small() {
  PrefilterSettings p;
  p.max_base_width = 16;
  p.specular_levels = 3;
  p.samples = 4;
  p.irradiance_width = 8;
  return p;
}

TEST(EnvironmentTables, ATableIsKeptPerEnvironmentSizeAndTurn) {
  EnvironmentCache environments(probe_device(), {});
  RenderSettings s;
  s.environment = "white";
  auto env = environments.get(s, small());
  ASSERT_TRUE(env) << env.error().detail;
  EnvironmentTables tables(probe_device());
  const auto frame = environment_frame(s);
  auto first = tables.get(*env, 32, frame);
  ASSERT_TRUE(first) << first.error().detail;
  ASSERT_NE(first->get(), nullptr);
  EXPECT_EQ((*first)->size(), EnvironmentTables::table_bytes(32, 3));
  EXPECT_EQ(tables.get(*env, 32, frame)->get(), first->get());
  EXPECT_NE(tables.get(*env, 40, frame)->get(), first->get());
  s.environment_rotation = 90;
  EXPECT_NE(tables.get(*env, 32, environment_frame(s))->get(), first->get());
  // The white furnace: irradiance / pi and every level are 1 wherever the sphere is.
  const float* t = (*first)->as<float>();
  const std::size_t centre = (16 * 32 + 16) * 4;  // pixel (16, 16), its 4 entries of vec4
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(t[(centre + k) * 4], 1.0f, 1e-4f) << "entry " << k;
  for (int k = 0; k < 4; ++k) EXPECT_EQ(t[k * 4], 0.0f) << "corner pixel, entry " << k;
}

// The view's lobe under the white furnace: both of its estimates see 1, so every level stays 1 at
// grazing pixels too, where the levels of roughness 0.2 and 0.4 are scaled by it.
TEST(EnvironmentTables, TheViewsLobeKeepsTheWhiteFurnaceAtOneAtGrazingView) {
  EnvironmentCache environments(probe_device(), {});
  RenderSettings s;
  s.environment = "white";
  PrefilterSettings p = small();
  p.specular_levels = 6;
  auto env = environments.get(s, p);
  ASSERT_TRUE(env) << env.error().detail;
  EnvironmentTables tables(probe_device());
  auto table = tables.get(*env, 32, environment_frame(s));
  ASSERT_TRUE(table) << table.error().detail;
  ASSERT_NE(table->get(), nullptr);
  const float* t = (*table)->as<float>();
  // Pixels (16, 2) and (2, 16): about 0.88 of the sphere's radius out, n.v about 0.5.
  for (std::size_t pixel : {std::size_t(2 * 32 + 16), std::size_t(16 * 32 + 2)})
    for (int k = 0; k < 7; ++k)
      EXPECT_NEAR(t[(pixel * 7 + k) * 4], 1.0f, 1e-4f) << "pixel " << pixel << ", entry " << k;
}

TEST(EnvironmentTables, NoTablePastHalfTheBudget) {
  EnvironmentCache environments(probe_device(), {});
  RenderSettings s;
  s.environment = "white";
  auto env = environments.get(s, small());
  ASSERT_TRUE(env) << env.error().detail;
  EnvironmentTables tables(probe_device());
  const int too_big = 1024;  // 1024^2 pixels x 4 entries x 16 bytes = 64 MB
  ASSERT_GT(EnvironmentTables::table_bytes(too_big, 3), EnvironmentTables::kMaxBytes / 2);
  auto none = tables.get(*env, too_big, environment_frame(s));
  ASSERT_TRUE(none) << none.error().detail;
  EXPECT_EQ(none->get(), nullptr);
}

}  // namespace
}  // namespace swatchd::compute
