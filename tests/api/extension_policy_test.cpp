// extensionsRequired (api/extension_policy.hpp): drawn extensions pass, ignorable ones warn with a
// reason, anything else is refused naming it.
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// ---- drawn
// ----------------------------------------------------------------------------------------

TEST(ExtensionPolicy, AcceptsRequiredExtensionsTheRendererNowDraws) {
  for (const char* ext :
       {"KHR_texture_transform", "KHR_materials_transmission", "KHR_materials_volume",
        "KHR_materials_dispersion", "KHR_materials_clearcoat", "KHR_materials_iridescence",
        "KHR_materials_sheen", "KHR_materials_anisotropy"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material();
    b.require_extension(ext);
    auto r = load(b.upload_gltf());
    ASSERT_TRUE(r.ok()) << r.error().detail;
    EXPECT_TRUE(r->warnings.empty());
  }
}

TEST(ExtensionPolicy, AcceptsRequiredExtensionsItRendersOrIgnores) {
  GltfBuilder b;
  b.material().unlit();
  for (const char* ext : {"KHR_materials_ior", "KHR_materials_specular", "KHR_materials_unlit",
                          "KHR_materials_emissive_strength"}) {
    b.require_extension(ext);
  }
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());

  GltfBuilder c;
  c.material();
  c.require_extension("KHR_draco_mesh_compression").require_extension("KHR_lights_punctual");
  auto r2 = load(c.upload_gltf());
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  ASSERT_EQ(r2->warnings.size(), 2u);
  EXPECT_EQ(r2->warnings[0].code, "required_extension_ignored");
  EXPECT_EQ(r2->warnings[0].pointer, "/extensionsRequired/0");
}

TEST(ExtensionPolicy, WarnsAboutUsedExtensionsItDoesNotRender) {
  GltfBuilder b;
  b.material().extension("KHR_materials_diffuse_transmission",
                         {{"diffuseTransmissionFactor", 1.0}});
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->materials[0].warnings.size(), 1u);
  EXPECT_EQ(r->materials[0].warnings[0].code, "extension_not_rendered");
  EXPECT_EQ(r->materials[0].warnings[0].pointer,
            "/materials/0/extensions/KHR_materials_diffuse_transmission");
}

// ---- ignorable
// ------------------------------------------------------------------------------------

TEST(ExtensionPolicy, RequiredExtensionsOnlyAboutMeshesLightsAnimationOrMetadataWarn) {
  for (const char* ext :
       {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_mesh_quantization",
        "EXT_mesh_gpu_instancing", "KHR_lights_punctual", "KHR_materials_variants",
        "KHR_animation_pointer", "KHR_xmp_json_ld", "KHR_xmp"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material("m").base_color(0.5, 0.5, 0.5, 1);
    b.require_extension(ext);
    auto r = load(b.upload_gltf());
    ASSERT_TRUE(r.ok()) << r.error().detail;
    ASSERT_EQ(r->warnings.size(), 1u);
    const api::Warning& w = r->warnings[0];
    EXPECT_EQ(w.code, "required_extension_ignored");
    EXPECT_EQ(w.pointer, "/extensionsRequired/0");
    EXPECT_NE(w.detail.find(ext), std::string::npos) << w.detail;
    EXPECT_NE(w.detail.find("swatch"), std::string::npos) << w.detail;  // says why
  }
}

TEST(ExtensionPolicy, DracoRequiredStillYieldsSwatchesAndDiffuseTransmissionRequiredIsRefused) {
  GltfBuilder draco;
  draco.material("m");
  draco.require_extension("KHR_draco_mesh_compression");
  draco.mesh_with_external_buffer("mesh.bin", 36);  // the compressed mesh, not uploaded
  auto r = load(draco.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.size(), 1u);
  const auto* w = find_warning(r->warnings, "required_extension_ignored");
  ASSERT_NE(w, nullptr);
  EXPECT_NE(w->detail.find("mesh"), std::string::npos) << w->detail;

  GltfBuilder dt;
  dt.material().extension("KHR_materials_diffuse_transmission",
                          {{"diffuseTransmissionFactor", 0.5}});
  dt.require_extension("KHR_materials_diffuse_transmission");
  auto r2 = load(dt.upload_gltf());
  ASSERT_FALSE(r2.ok());
  EXPECT_EQ(r2.error().code, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(api::http_status(r2.error().code), 422);
  EXPECT_EQ(r2.error().pointer, "/extensionsRequired/0");
  EXPECT_NE(r2.error().detail.find("KHR_materials_diffuse_transmission"), std::string::npos);

  GltfBuilder aniso;  // rendered: allowed in extensionsRequired
  aniso.material().extension("KHR_materials_anisotropy", {{"anisotropyStrength", 0.5}});
  aniso.require_extension("KHR_materials_anisotropy");
  auto r3 = load(aniso.upload_gltf());
  ASSERT_TRUE(r3.ok()) << r3.error().detail;
  EXPECT_TRUE(r3->materials[0].warnings.empty());
}

TEST(ExtensionPolicy, UsedButNotRequiredIgnorableExtensionsAreSilent) {
  GltfBuilder b;
  b.material();
  b.use_extension("KHR_lights_punctual").use_extension("KHR_xmp_json_ld");
  auto r = load(b.upload_gltf());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_TRUE(r->warnings.empty());
}

// ---- refused
// --------------------------------------------------------------------------------------

TEST(ExtensionPolicy, RejectsRequiredExtensionThatChangesTheLook) {
  for (const char* ext : {"KHR_texture_basisu", "KHR_materials_diffuse_transmission",
                          "KHR_materials_pbrSpecularGlossiness", "VENDOR_x"}) {
    SCOPED_TRACE(ext);
    GltfBuilder b;
    b.material();
    b.require_extension("KHR_materials_ior").require_extension(ext);
    auto r = load(b.upload_gltf());
    EXPECT_ERROR(r, ErrorCode::UnsupportedExtension);
    EXPECT_NE(r.error().detail.find(ext), std::string::npos);
    EXPECT_EQ(r.error().pointer, "/extensionsRequired/1");
    EXPECT_EQ(api::http_status(r.error().code), 422);
  }
}

TEST(ExtensionPolicy, RefusesRequiredSpecGlossNamingTheFallbackItWouldShow) {
  GltfBuilder b;
  b.material().spec_gloss();
  b.require_extension("KHR_materials_pbrSpecularGlossiness");
  auto r = load(b.upload_gltf());
  EXPECT_ERROR(r, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(r.error().pointer, "/extensionsRequired/0");
  EXPECT_NE(r.error().detail.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos);
  EXPECT_NE(r.error().detail.find("fallback"), std::string::npos) << r.error().detail;

  // Used but not required: the fallback renders, with a warning.
  GltfBuilder c;
  c.material().spec_gloss();
  c.use_extension("KHR_materials_pbrSpecularGlossiness");
  auto r2 = load(c.upload_gltf());
  ASSERT_TRUE(r2.ok()) << r2.error().detail;
  EXPECT_TRUE(r2->materials[0].spec_gloss);
  EXPECT_TRUE(has_warning(r2->materials[0].warnings, "spec_gloss_not_supported"));
}

}  // namespace
