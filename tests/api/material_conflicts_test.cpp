// Spec conflicts that still render (api/material_conflicts.cpp): each a material warning at the
// extension's pointer.
#include <array>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

TEST(MaterialConflicts, WarnsWhenIorIsCombinedWithUnlit) {
  auto r = load_material([](auto& m) { m.unlit().ior(1.33).specular(0.5); });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials[1];
  EXPECT_TRUE(m.unlit);
  const auto* w = find_warning(m.warnings, "ior_with_unlit");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/extensions/KHR_materials_ior");
  EXPECT_TRUE(has_warning(m.warnings, "specular_with_unlit"));
  EXPECT_TRUE(r->materials[0].warnings.empty());
}

TEST(MaterialConflicts, WarnsThatSpecGlossIsRenderedAsTheMetalRoughFallback) {
  auto r = load_material([](auto& m) {
    m.base_color(0.5, 0.5, 0.5, 1).spec_gloss({{"diffuseFactor", {1, 0, 0, 1}}}).ior(1.4);
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = r->materials[1];
  EXPECT_TRUE(m.spec_gloss);
  EXPECT_EQ(m.base_color, (std::array<float, 4>{0.5f, 0.5f, 0.5f, 1}));
  EXPECT_TRUE(has_warning(m.warnings, "spec_gloss_not_supported"));
  const auto* w = find_warning(m.warnings, "ior_with_spec_gloss");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, "/materials/1/extensions/KHR_materials_ior");
}

TEST(MaterialConflicts, VolumeWithoutTransmissionWarns) {
  auto opaque = load_textured_material([](MaterialBuilder& m) {
    m.extension("KHR_materials_volume", {{"thicknessFactor", 1.0}});
  });
  ASSERT_TRUE(opaque.ok()) << opaque.error().detail;
  const auto* w = find_warning(material_of(opaque).warnings, "volume_without_transmission");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->pointer.find("KHR_materials_volume"), std::string::npos) << w->pointer;
  auto glass = load_textured_material([](MaterialBuilder& m) {
    m.transmission(1).extension("KHR_materials_volume", {{"thicknessFactor", 1.0}});
  });
  ASSERT_TRUE(glass.ok()) << glass.error().detail;
  EXPECT_EQ(find_warning(material_of(glass).warnings, "volume_without_transmission"), nullptr);
}

TEST(MaterialConflicts, DispersionWithoutVolumeWarnsAndIsIgnored) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.transmission(1).extension("KHR_materials_dispersion", {{"dispersion", 0.5}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material& m = material_of(r);
  EXPECT_EQ(m.dispersion, 0.0f);
  const auto* w = find_warning(m.warnings, "dispersion_without_volume");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, kM + "KHR_materials_dispersion");
  EXPECT_NE(w->detail.find("0.5"), std::string::npos) << w->detail;
  EXPECT_NE(w->detail.find("KHR_materials_volume"), std::string::npos) << w->detail;
  EXPECT_EQ(m.warnings.size(), 1u);
}

TEST(MaterialConflicts, IorZeroOnAVolumeWarnsButThinWalledDoesNot) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.ior(0).transmission(1).extension("KHR_materials_volume", {{"thicknessFactor", 1}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(material_of(r).ior, 0.0);
  const auto* w = find_warning(material_of(r).warnings, "ior_zero_with_volume");
  ASSERT_NE(w, nullptr);
  EXPECT_EQ(w->pointer, kM + "KHR_materials_ior");

  // thicknessFactor 0: thin-walled, not volumetric.
  auto thin = load_textured_material([](MaterialBuilder& m) {
    m.ior(0).transmission(1).extension("KHR_materials_volume", Json::object());
  });
  ASSERT_TRUE(thin.ok()) << thin.error().detail;
  EXPECT_TRUE(material_of(thin).warnings.empty());
}

TEST(MaterialConflicts, IorAndDispersionWithUnlitOrSpecGlossWarn) {
  auto r = load_textured_material([](MaterialBuilder& m) {
    m.unlit()
        .ior(1.4)
        .extension("KHR_materials_volume", {{"thicknessFactor", 1}})
        .extension("KHR_materials_dispersion", {{"dispersion", 0.1}});
  });
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_NE(find_warning(material_of(r).warnings, "ior_with_unlit"), nullptr);
  EXPECT_NE(find_warning(material_of(r).warnings, "dispersion_with_unlit"), nullptr);

  auto r2 = load_textured_material([](MaterialBuilder& m) {
    m.spec_gloss().ior(1.4).extension("KHR_materials_dispersion", {{"dispersion", 0.1}});
  });
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_NE(find_warning(material_of(r2).warnings, "ior_with_spec_gloss"), nullptr);
  EXPECT_NE(find_warning(material_of(r2).warnings, "dispersion_with_spec_gloss"), nullptr);
  EXPECT_NE(find_warning(material_of(r2).warnings, "dispersion_without_volume"), nullptr);
}

}  // namespace
