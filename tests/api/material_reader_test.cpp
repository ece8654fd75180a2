// The core material fields (api/material_reader.hpp): glTF defaults, every factor and texture slot
// read, and every value the schema forbids rejected with its JSON pointer, never clamped.
#include <array>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// ---- defaults and reads
// ---------------------------------------------------------------------------

TEST(MaterialReader, AppliesGltfDefaultsWhenFieldsAreAbsent) {
  auto r = load(gltf_text(R"({"asset":{"version":"2.0"},"materials":[{}]})"));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials.at(0);
  EXPECT_EQ(m.index, 0);
  EXPECT_EQ(m.name, "");
  EXPECT_EQ(m.base_color, (std::array<float, 4>{1, 1, 1, 1}));
  EXPECT_EQ(m.metallic, 1.0f);
  EXPECT_EQ(m.roughness, 1.0f);
  EXPECT_EQ(m.emissive, (std::array<float, 3>{0, 0, 0}));
  EXPECT_EQ(m.emissive_strength, 1.0f);
  EXPECT_EQ(m.ior, 1.5);
  EXPECT_EQ(m.specular, 1.0f);
  EXPECT_EQ(m.specular_color, (std::array<float, 3>{1, 1, 1}));
  EXPECT_FALSE(m.texture(TextureSlot::BaseColor).present());
  EXPECT_TRUE(m.extensions.empty());
  EXPECT_FALSE(m.unlit);
  EXPECT_FALSE(m.spec_gloss);
  EXPECT_TRUE(m.warnings.empty());

  // An empty KHR_materials_ior / specular object keeps the defaults too.
  auto r2 = load_material(
      [](auto& m2) { m2.extension("KHR_materials_ior").extension("KHR_materials_specular"); });
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_EQ(r2->materials[1].ior, 1.5);
  EXPECT_EQ(r2->materials[1].specular, 1.0f);
}

TEST(MaterialReader, ReadsAllFactorsAndTextureSlots) {
  GltfBuilder b;
  const int t = b.texture(b.image_embedded(test::make_png(2, 2)));
  b.material("full")
      .base_color(0.1, 0.2, 0.3, 0.4)
      .metallic(0.25)
      .roughness(0.75)
      .emissive(0.5, 0.6, 0.7)
      .emissive_strength(8)
      .ior(1.76)
      .specular(0.5)
      .specular_color(1, 2, 3)
      .transmission(1)
      .base_color_texture(t, 1)
      .metallic_roughness_texture(t)
      .normal_texture(t, 0.5)
      .occlusion_texture(t, 0.25)
      .emissive_texture(t)
      .set("/extensions/KHR_materials_specular/specularTexture", {{"index", t}})
      .set("/extensions/KHR_materials_specular/specularColorTexture",
           {{"index", t}, {"texCoord", 2}});
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials.at(0);
  EXPECT_EQ(m.base_color, (std::array<float, 4>{0.1f, 0.2f, 0.3f, 0.4f}));
  EXPECT_FLOAT_EQ(m.metallic, 0.25f);
  EXPECT_FLOAT_EQ(m.roughness, 0.75f);
  EXPECT_EQ(m.emissive, (std::array<float, 3>{0.5f, 0.6f, 0.7f}));
  EXPECT_FLOAT_EQ(m.emissive_strength, 8.0f);
  EXPECT_DOUBLE_EQ(m.ior, 1.76);
  EXPECT_FLOAT_EQ(m.specular, 0.5f);
  EXPECT_EQ(m.specular_color, (std::array<float, 3>{1, 2, 3}));
  EXPECT_EQ(m.texture(TextureSlot::BaseColor).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::BaseColor).tex_coord, 1);
  EXPECT_EQ(m.texture(TextureSlot::MetallicRoughness).texture, t);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Normal).scale, 0.5f);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Occlusion).scale, 0.25f);
  EXPECT_EQ(m.texture(TextureSlot::Emissive).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::Specular).texture, t);
  EXPECT_EQ(m.texture(TextureSlot::SpecularColor).tex_coord, 2);
  EXPECT_EQ(m.extensions,
            (std::vector<std::string>{"KHR_materials_emissive_strength", "KHR_materials_ior",
                                      "KHR_materials_specular", "KHR_materials_transmission"}));
}

// ---- reject, never clamp
// --------------------------------------------------------------------------

TEST(MaterialReader, RejectsRoughnessOutsideZeroToOne) {
  expect_invalid_field(load_material([](auto& m) { m.roughness(-0.1); }),
                       "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "-0.1");
  expect_invalid_field(load_material([](auto& m) { m.roughness(1.1); }),
                       "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "1.1");
  expect_invalid_field(load_material([](auto& m) { m.metallic(2); }),
                       "/materials/1/pbrMetallicRoughness/metallicFactor", "metallicFactor", "2");
}

TEST(MaterialReader, RejectsBaseColorWithThreeComponents) {
  auto r = load_material([](auto& m) {
    m.set("/pbrMetallicRoughness/baseColorFactor", {1, 0, 0});
  });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/baseColorFactor", "baseColorFactor",
                       "4");
  auto r2 = load_material([](auto& m) { m.base_color(1, 0, 1.5, 1); });
  expect_invalid_field(r2, "/materials/1/pbrMetallicRoughness/baseColorFactor/2",
                       "baseColorFactor[2]", "1.5");
  auto r3 = load_material([](auto& m) {
    m.set("/pbrMetallicRoughness/baseColorFactor", {1, 0, "0", 1});
  });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

TEST(MaterialReader, RejectsNonNumericFactors) {
  auto r = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", "0.5"); });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/roughnessFactor", "roughnessFactor",
                       "not a number");
  auto r2 = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", true); });
  EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
  auto r3 = load_material([](auto& m) { m.set("/pbrMetallicRoughness/roughnessFactor", nullptr); });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

TEST(MaterialReader, RejectsEmissiveOutOfRangeOrWrongArity) {
  expect_invalid_field(load_material([](auto& m) { m.emissive(0, 2, 0); }),
                       "/materials/1/emissiveFactor/1", "emissiveFactor[1]", "2");
  auto r = load_material([](auto& m) { m.set("/emissiveFactor", {1, 1, 1, 1}); });
  expect_invalid_field(r, "/materials/1/emissiveFactor", "emissiveFactor", "3");
  expect_invalid_field(load_material([](auto& m) { m.emissive_strength(-1); }),
                       "/materials/1/extensions/KHR_materials_emissive_strength/emissiveStrength",
                       "emissiveStrength", "-1");
}

TEST(MaterialReader, RejectsIorBetweenZeroAndOneOrNegative) {
  for (double ior : {0.5, -1.0, 0.999999}) {
    SCOPED_TRACE(ior);
    auto r = load_material([ior](auto& m) { m.ior(ior); });
    expect_invalid_field(r, "/materials/1/extensions/KHR_materials_ior/ior", "ior",
                         Json(ior).dump());
  }
  auto r = load_material([](auto& m) { m.set("/extensions/KHR_materials_ior/ior", "1.5"); });
  EXPECT_ERROR(r, ErrorCode::InvalidGltf);
}

TEST(MaterialReader, AcceptsIorZeroOneAndHuge) {
  for (double ior : {0.0, 1.0, 1e30, 1.5, 2.42}) {
    SCOPED_TRACE(ior);
    auto r = load_material([ior](auto& m) { m.ior(ior); });
    ASSERT_TRUE(r.ok()) << r.error().detail;
    EXPECT_EQ(r->materials[1].ior, ior);
  }
}

TEST(MaterialReader, ValidatesSpecular) {
  auto ok = load_material([](auto& m) { m.specular(0.25).specular_color(2, 0.5, 10); });
  ASSERT_TRUE(ok.ok()) << ok.error().detail;
  EXPECT_FLOAT_EQ(ok->materials[1].specular, 0.25f);
  EXPECT_EQ(ok->materials[1].specular_color, (std::array<float, 3>{2, 0.5f, 10}));
  expect_invalid_field(load_material([](auto& m) { m.specular(1.5); }),
                       "/materials/1/extensions/KHR_materials_specular/specularFactor",
                       "specularFactor", "1.5");
  expect_invalid_field(load_material([](auto& m) { m.specular_color(1, -1, 1); }),
                       "/materials/1/extensions/KHR_materials_specular/specularColorFactor/1",
                       "specularColorFactor[1]", "-1");
  auto huge = load_material([](auto& m) { m.specular_color(1, 1e300, 1); });
  EXPECT_ERROR(huge, ErrorCode::InvalidGltf);
}

TEST(MaterialReader, RejectsTextureIndexThatDoesNotExist) {
  auto r = load_material([](auto& m) { m.base_color_texture(3); });
  expect_invalid_field(r, "/materials/1/pbrMetallicRoughness/baseColorTexture/index", "index", "3");
  auto r2 = load_material([](auto& m) { m.set("/normalTexture", {{"texCoord", 0}}); });
  EXPECT_ERROR(r2, ErrorCode::InvalidGltf);
  EXPECT_EQ(r2.error().pointer, "/materials/1/normalTexture/index");
  auto r3 = load_material([](auto& m) {
    m.set("/extensions/KHR_materials_specular/specularTexture", {{"index", 0}});
  });
  EXPECT_ERROR(r3, ErrorCode::InvalidGltf);
}

}  // namespace
