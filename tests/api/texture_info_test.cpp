// textureInfo and KHR_texture_transform (api/texture_info.hpp).
#include <array>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

TEST(TextureInfo, ReadsTextureTransformOnEveryTextureInfo) {
  const Json transform = {
      {"offset", {0.25, -1.5}}, {"rotation", 1.5707963}, {"scale", {2, -0.5}}, {"texCoord", 1}};
  auto with = [&](Json info) {
    info["extensions"]["KHR_texture_transform"] = transform;
    return info;
  };
  auto r = load_textured_material([&](MaterialBuilder& m) {
    m.set("/pbrMetallicRoughness/baseColorTexture", with({{"index", 0}}))
        .set("/normalTexture", with({{"index", 0}, {"scale", 0.5}}))
        .extension("KHR_materials_clearcoat", {{"clearcoatNormalTexture", with({{"index", 0}})}})
        .extension("KHR_materials_sheen",
                   {{"sheenRoughnessTexture", with({{"index", 0}, {"texCoord", 3}})}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  for (TextureSlot s : {TextureSlot::BaseColor, TextureSlot::Normal, TextureSlot::ClearcoatNormal,
                        TextureSlot::SheenRoughness}) {
    SCOPED_TRACE(api::texture_slot_name(s));
    const api::TextureTransform& t = m.texture(s).transform;
    EXPECT_TRUE(t.present);
    EXPECT_EQ(t.offset, (std::array<float, 2>{0.25f, -1.5f}));
    EXPECT_FLOAT_EQ(t.rotation, 1.5707963f);
    EXPECT_EQ(t.scale, (std::array<float, 2>{2.0f, -0.5f}));
    EXPECT_EQ(t.tex_coord, 1);
  }
  // The textureInfo's own texCoord is kept; the transform's texCoord is the override.
  EXPECT_EQ(m.texture(TextureSlot::SheenRoughness).tex_coord, 3);
  EXPECT_FLOAT_EQ(m.texture(TextureSlot::Normal).scale, 0.5f);
  // Untransformed slots stay identity.
  EXPECT_FALSE(m.texture(TextureSlot::Emissive).transform.present);
  EXPECT_TRUE(m.warnings.empty()) << m.warnings[0].code;
}

TEST(TextureInfo, TextureTransformDefaultsAreIdentity) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture",
          {{"index", 0}, {"extensions", {{"KHR_texture_transform", Json::object()}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::TextureTransform& t = material_of(r).texture(TextureSlot::Emissive).transform;
  EXPECT_TRUE(t.present);
  EXPECT_EQ(t.offset, (std::array<float, 2>{0, 0}));
  EXPECT_EQ(t.rotation, 0.0f);
  EXPECT_EQ(t.scale, (std::array<float, 2>{1, 1}));
  EXPECT_EQ(t.tex_coord, -1);
}

TEST(TextureInfo, RejectsBadTextureTransforms) {
  const std::string p = "/materials/1/emissiveTexture/extensions/KHR_texture_transform";
  auto load_tt = [](Json tt) {
    return load_textured_material([&](MaterialBuilder& m) {
      m.set("/emissiveTexture", {{"index", 0}, {"extensions", {{"KHR_texture_transform", tt}}}});
    });
  };
  expect_rejected(load_tt({{"offset", {1}}}), p + "/offset", "offset", "exactly 2");
  expect_rejected(load_tt({{"offset", {0, "1"}}}), p + "/offset/1", "offset[1]", "not a number");
  expect_rejected(load_tt({{"scale", {1, 1, 1}}}), p + "/scale", "scale", "exactly 2");
  expect_rejected(load_tt({{"scale", {1e300, 1}}}), p + "/scale/0", "scale[0]",
                  "does not fit a float");
  expect_rejected(load_tt({{"rotation", "0.5"}}), p + "/rotation", "rotation", "not a number");
  expect_rejected(load_tt({{"texCoord", -1}}), p + "/texCoord", "texCoord", "negative");
  expect_rejected(load_tt({{"texCoord", 1.5}}), p + "/texCoord", "texCoord", "not an integer");
  expect_rejected(load_tt(Json::array()), p, "KHR_texture_transform", "not an object");
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture", {{"index", 0}, {"extensions", 1}});
  });
  expect_rejected(r, "/materials/1/emissiveTexture/extensions", "extensions", "not an object");
}

TEST(TextureInfo, OtherTextureInfoExtensionsAreWarnedNotRendered) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.set("/emissiveTexture",
          {{"index", 0}, {"extensions", {{"VENDOR_uv_magic", Json::object()}}}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const auto* w = find_warning(material_of(r).warnings, "extension_not_rendered");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/emissiveTexture/extensions/VENDOR_uv_magic");
}

}  // namespace
