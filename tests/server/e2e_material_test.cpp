// The full material over HTTP, end to end on the real server and renderer: a glass ball, a
// coated, a sheen, a film and a brushed (anisotropic) material in one request, with the pattern
// backdrop; the manifest names each swatch's shader variant and the energy its truncated interior
// bounces left out; a missing texture image is a warning, and strict=true refuses it.
#include <gtest/gtest.h>

#include <string>

#include "tests/server/e2e_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using swatchd::e2e::decode;
using swatchd::e2e::json;
using swatchd::e2e::problem_of;
using swatchd::e2e::RealServer;
using swatchd::test::GltfBuilder;

TEST(E2eMaterial, EveryLayerRendersWithItsVariantNamedInTheManifest) {
  RealServer s;
  GltfBuilder b;
  b.material("glass")
      .base_color(1, 1, 1)
      .metallic(0)
      .roughness(0)
      .extension("KHR_materials_transmission", {{"transmissionFactor", 1.0}})
      .extension("KHR_materials_volume", {{"thicknessFactor", 1.0},
                                          {"attenuationColor", {0.9, 0.6, 0.3}},
                                          {"attenuationDistance", 2.0}})
      .extension("KHR_materials_dispersion", {{"dispersion", 2.0}});
  b.material("coat")
      .base_color(0.6, 0.1, 0.1)
      .metallic(0)
      .roughness(0.5)
      .extension("KHR_materials_clearcoat",
                 {{"clearcoatFactor", 1.0}, {"clearcoatRoughnessFactor", 0.1}});
  b.material("velvet")
      .base_color(0.1, 0.1, 0.3)
      .metallic(0)
      .roughness(0.8)
      .extension("KHR_materials_sheen",
                 {{"sheenColorFactor", {1.0, 0.8, 0.8}}, {"sheenRoughnessFactor", 0.4}});
  b.material("film")
      .base_color(0.05, 0.05, 0.05)
      .metallic(0)
      .roughness(0.2)
      .extension("KHR_materials_iridescence",
                 {{"iridescenceFactor", 1.0}, {"iridescenceThicknessMaximum", 400}});
  b.material("brushed")
      .base_color(0.8, 0.8, 0.8)
      .metallic(1)
      .roughness(0.3)
      .extension("KHR_materials_anisotropy",
                 {{"anisotropyStrength", 0.8}, {"anisotropyRotation", 0.5}});
  b.material("plain").base_color(0.5, 0.5, 0.5).metallic(0).roughness(0.5);
  for (const char* e :
       {"KHR_materials_transmission", "KHR_materials_volume", "KHR_materials_dispersion",
        "KHR_materials_clearcoat", "KHR_materials_sheen", "KHR_materials_iridescence",
        "KHR_materials_anisotropy"})
    b.require_extension(e);
  auto res =
      s.client()->Post("/v1/swatches?size=32&layout=json&background=pattern&ior=material,1.33",
                       b.gltf_json(), "model/gltf+json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Swatch-Variants"), "6");
  const json m = json::parse(res->body, nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  EXPECT_EQ(m["options"].value("background", ""), "pattern");
  const std::map<std::string, std::string> expected = {
      {"glass", "FEATURE_DISPERSION,FEATURE_TRANSMISSION,FEATURE_VOLUME"},
      {"coat", "FEATURE_CLEARCOAT"},
      {"velvet", "FEATURE_SHEEN"},
      {"film", "FEATURE_IRIDESCENCE"},
      {"brushed", "FEATURE_ANISOTROPY"},
      {"plain", ""}};
  ASSERT_EQ(m["swatches"].size(), 12u);
  for (const json& sw : m["swatches"]) {
    const std::string name = sw["material"].value("name", "");
    SCOPED_TRACE(name);
    EXPECT_EQ(sw.value("variant", "?"), expected.at(name));
    const double truncated = sw.value("transmission_truncated", -1.0);
    if (name == "glass") {
      EXPECT_GE(truncated, 0.0);
      EXPECT_LT(truncated, 0.01);  // smooth, 32 chords: below 1 / (e 33)
    } else {
      EXPECT_EQ(truncated, 0.0);
    }
    auto img = decode(swatchd::e2e::base64_decode(sw["image"].value("base64", "")));
    ASSERT_TRUE(img);
    EXPECT_EQ(img->width, 32);
  }
}

TEST(E2eMaterial, AMissingTextureImageIsAWarningAndStrictRefusesIt) {
  RealServer s;
  GltfBuilder b;
  b.material("textured")
      .base_color_texture(b.texture(b.image_external("albedo.png", std::nullopt)))
      .metallic(0)
      .roughness(0.5);
  auto ok = s.client()->Post("/v1/swatches?size=16&layout=json", b.gltf_json(), "model/gltf+json");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  EXPECT_NE(ok->get_header_value("Swatch-Warnings").find("texture_missing"), std::string::npos)
      << ok->get_header_value("Swatch-Warnings");
  const json m = json::parse(ok->body, nullptr, false);
  EXPECT_EQ(m["swatches"][0].value("variant", "?"), "");  // rendered without the texture
  auto strict =
      s.client()->Post("/v1/swatches?size=16&strict=true", b.gltf_json(), "model/gltf+json");
  ASSERT_TRUE(strict);
  EXPECT_EQ(strict->status, 422);
  EXPECT_NE(problem_of(strict).value("detail", "").find("texture_missing"), std::string::npos);
}

}  // namespace
