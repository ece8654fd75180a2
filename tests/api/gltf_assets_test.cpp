// load_gltf on the real third-party inputs in $SWATCHD_SHARED_DIR/assets (Khronos sample models
// and the glTF-Validator test files with their expected reports). Skips when the folder is absent.
#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "api/gltf_upload.hpp"
#include "tests/support/test_env.hpp"

namespace {

namespace fs = std::filesystem;
using namespace swatchd;
using api::ErrorCode;

std::optional<fs::path> assets_dir() {
  auto shared = test::shared_dir();
  if (!shared) return std::nullopt;
  fs::path p = fs::path(*shared) / "assets" / "gltf";
  if (!fs::is_directory(p)) return std::nullopt;
  return p;
}

#define REQUIRE_ASSETS(var)                                    \
  const auto var##_opt = assets_dir();                         \
  if (!var##_opt) GTEST_SKIP() << swatchd::test::kNoSharedDir; \
  const fs::path var = *var##_opt

api::Upload upload_for(const fs::path& file) {
  return test::sample_asset_upload(file.string());
}

std::vector<fs::path> model_files(const fs::path& gltf_dir) {
  std::vector<fs::path> files;
  for (const auto& model : fs::directory_iterator(gltf_dir)) {
    if (!model.is_directory() || model.path().filename() == "glTF-Validator-tests") continue;
    for (const auto& variant : fs::directory_iterator(model.path())) {
      if (!variant.is_directory() || variant.path().filename().string().rfind("glTF", 0) != 0)
        continue;
      for (const auto& f : fs::directory_iterator(variant.path())) {
        const std::string ext = f.path().extension().string();
        if (ext == ".glb" || ext == ".gltf") files.push_back(f.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

const api::Material* by_name(const api::Asset& asset, const std::string& name) {
  for (const auto& m : asset.materials) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

TEST(GltfAssets, EverySampleModelLoadsOrFailsWithAnApiError) {
  REQUIRE_ASSETS(dir);
  const auto files = model_files(dir);
  ASSERT_GE(files.size(), 20u) << "expected the sample models of shared/assets/README.md";
  int loaded = 0, refused = 0;
  for (const auto& file : files) {
    SCOPED_TRACE(file.string());
    auto r = api::load_gltf(upload_for(file), api::Limits{});
    if (r.ok()) {
      ++loaded;
      EXPECT_FALSE(r->materials.empty());
      for (const auto& m : r->materials) EXPECT_TRUE(api::is_valid_ior(m.ior));
    } else if (r.error().code == api::ErrorCode::UnsupportedExtension) {
      // Valid glTF that requires an extension the renderer does not draw: refused, as glTF 2.0
      // section 3.12 says (SpecGlossVsMetalRough.gltf requires pbrSpecularGlossiness).
      EXPECT_NE(r.error().detail.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos)
          << r.error().detail;
      ++refused;
    } else {
      ADD_FAILURE() << api::code_name(r.error().code) << ": " << r.error().detail << " at "
                    << r.error().pointer;  // every sample model is valid glTF
    }
  }
  EXPECT_EQ(loaded + refused, static_cast<int>(files.size()));
  EXPECT_LE(refused, 1) << "only SpecGlossVsMetalRough.gltf requires an extension not rendered";
}

TEST(GltfAssets, SampleModelsWithoutTheirSidecarsStillLoad) {
  // The same .gltf files uploaded alone: buffers / images missing are warnings, never errors, and
  // every texture slot sampling a missing image is dropped with texture_missing.
  REQUIRE_ASSETS(dir);
  for (const auto& file : model_files(dir)) {
    if (file.extension() != ".gltf") continue;
    SCOPED_TRACE(file.string());
    api::Upload up;
    up.document = test::read_file(file.string());
    auto r = api::load_gltf(up, api::Limits{});
    if (!r.ok() && r.error().code == ErrorCode::UnsupportedExtension) continue;  // as above
    ASSERT_TRUE(r.ok()) << r.error().detail;
    for (const auto& m : r->materials) {
      for (const auto& t : m.textures) {
        if (!t.present()) continue;
        const int image = r->textures.at(static_cast<std::size_t>(t.texture)).image;
        ASSERT_GE(image, 0);
        EXPECT_TRUE(r->images.at(static_cast<std::size_t>(image)).available) << m.name;
      }
    }
  }
}

TEST(GltfAssets, IorTestGridHas23MaterialsWithTheirNamedIors) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "IORTestGrid/glTF/IORTestGrid.gltf"), api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->materials.size(), 23u);
  int ior15 = 0;
  for (const auto& m : r->materials) {
    if (m.name.rfind("IOR1.5_", 0) == 0) {
      ++ior15;
      EXPECT_EQ(m.ior, 1.5) << m.name;
    }
    for (const char* prefix : {"IOR1.33_", "IOR1.76_", "IOR2.42_", "IOR1.0_"}) {
      if (m.name.rfind(prefix, 0) == 0) {
        EXPECT_DOUBLE_EQ(m.ior, std::stod(m.name.substr(3))) << m.name;
      }
    }
  }
  EXPECT_EQ(ior15, 4);
  // The .bin (meshes only) is not part of the shared assets: a warning, not an error.
  bool mesh_warning = false;
  for (const auto& w : r->warnings) mesh_warning |= w.code == "mesh_buffers_not_needed";
  EXPECT_TRUE(mesh_warning);
}

TEST(GltfAssets, TransmissionRoughnessTestDefaultsMatIor150To1_5) {
  REQUIRE_ASSETS(dir);
  for (const char* file : {"TransmissionRoughnessTest/glTF/TransmissionRoughnessTest.gltf",
                           "TransmissionRoughnessTest/glTF-Binary/TransmissionRoughnessTest.glb"}) {
    SCOPED_TRACE(file);
    auto r = api::load_gltf(upload_for(dir / file), api::Limits{});
    ASSERT_TRUE(r.ok()) << r.error().detail;
    const api::Material* m = by_name(*r, "Mat_IOR_1.50");
    ASSERT_NE(m, nullptr);
    EXPECT_EQ(m->ior, 1.5);
    const api::Material* m133 = by_name(*r, "Mat_IOR_1.33");
    ASSERT_NE(m133, nullptr);
    EXPECT_DOUBLE_EQ(m133->ior, 1.33);
    for (const auto& im : r->images) EXPECT_TRUE(im.available) << im.pointer;
  }
}

TEST(GltfAssets, UnlitTestMaterialsAreUnlit) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "UnlitTest/glTF-Binary/UnlitTest.glb"), api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  for (const auto& m : r->materials) EXPECT_TRUE(m.unlit) << m.name;
}

TEST(GltfAssets, SpecGlossVsMetalRoughIsRefusedAsItRequiresSpecGloss) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "SpecGlossVsMetalRough/glTF/SpecGlossVsMetalRough.gltf"),
                          api::Limits{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::UnsupportedExtension);
  EXPECT_EQ(r.error().pointer, "/extensionsRequired/0");
  EXPECT_NE(r.error().detail.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos);
}

TEST(GltfAssets, BoxTexturedSpecGlossUsesNotRequiresAndRendersTheFallback) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(
      upload_for(dir / "BoxTextured/glTF-pbrSpecularGlossiness/BoxTextured.gltf"), api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_FALSE(r->materials.empty());
  EXPECT_TRUE(r->materials[0].spec_gloss);
  bool warned = false;
  for (const auto& w : r->materials[0].warnings) warned |= w.code == "spec_gloss_not_supported";
  EXPECT_TRUE(warned);
}

TEST(GltfAssets, AttenuationTestReadsTransmissionAndVolume) {
  REQUIRE_ASSETS(dir);
  for (const char* file : {"AttenuationTest/glTF/AttenuationTest.gltf",
                           "AttenuationTest/glTF-Binary/AttenuationTest.glb"}) {
    SCOPED_TRACE(file);
    auto r = api::load_gltf(upload_for(dir / file), api::Limits{});
    ASSERT_TRUE(r.ok()) << r.error().detail;
    const api::Material* m = by_name(*r, "R2_ThicknessFac_1.5");
    ASSERT_NE(m, nullptr);
    EXPECT_TRUE(m->volume);
    EXPECT_FLOAT_EQ(m->transmission, 1.0f);
    EXPECT_FLOAT_EQ(m->thickness, 1.5f);
    EXPECT_EQ(m->attenuation_distance, 1.0);
    EXPECT_EQ(m->attenuation_color, (std::array<float, 3>{0.1f, 0.5f, 0.9f}));
    EXPECT_TRUE(m->warnings.empty()) << m->warnings[0].code;
    ASSERT_EQ(r->samplers.size(), 1u);
    EXPECT_EQ(r->samplers[0].mag_filter, api::SamplerSpec::kLinear);
    EXPECT_EQ(r->samplers[0].min_filter, api::SamplerSpec::kLinearMipmapLinear);
    EXPECT_EQ(r->samplers[0].wrap_s, api::SamplerSpec::kRepeat);
  }
}

TEST(GltfAssets, ClearCoatTestReadsTheCoat) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "ClearCoatTest/glTF-Binary/ClearCoatTest.glb"),
                          api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material* m = by_name(*r, "Simple_Coated");
  ASSERT_NE(m, nullptr);
  EXPECT_FLOAT_EQ(m->clearcoat, 1.0f);
  EXPECT_FLOAT_EQ(m->clearcoat_roughness, 0.03f);
  int with_coat_normal = 0;
  for (const auto& mm : r->materials)
    with_coat_normal += mm.texture(api::TextureSlot::ClearcoatNormal).present();
  EXPECT_GT(with_coat_normal, 0);
}

TEST(GltfAssets, IridescenceModelsReadTheFilm) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "IridescenceSuzanne/glTF-Binary/IridescenceSuzanne.glb"),
                          api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;  // requires KHR_materials_iridescence: now drawn
  ASSERT_EQ(r->materials.size(), 3u);
  const api::Material& film = r->materials[2];
  EXPECT_FLOAT_EQ(film.iridescence, 1.0f);
  EXPECT_FLOAT_EQ(film.iridescence_ior, 1.8f);
  EXPECT_FLOAT_EQ(film.iridescence_thickness_min, 200.0f);
  EXPECT_FLOAT_EQ(film.iridescence_thickness_max, 600.0f);
  EXPECT_TRUE(film.texture(api::TextureSlot::IridescenceThickness).present());
  EXPECT_FLOAT_EQ(r->materials[0].iridescence_thickness_min, 100.0f);  // default

  auto spheres = api::load_gltf(
      upload_for(dir / "IridescenceDielectricSpheres/glTF/IridescenceDielectricSpheres.gltf"),
      api::Limits{});
  ASSERT_TRUE(spheres.ok()) << spheres.error().detail;
  EXPECT_FLOAT_EQ(spheres->materials.at(1).iridescence_ior, 1.17f);
  EXPECT_FLOAT_EQ(spheres->materials.at(1).iridescence_thickness_max, 100.0f);
}

TEST(GltfAssets, TextureTransformTestReadsEveryTransform) {
  REQUIRE_ASSETS(dir);
  auto r = api::load_gltf(upload_for(dir / "TextureTransformTest/glTF/TextureTransformTest.gltf"),
                          api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  const api::Material* offset = by_name(*r, "Offset U");
  ASSERT_NE(offset, nullptr);
  const auto& t = offset->texture(api::TextureSlot::BaseColor).transform;
  EXPECT_TRUE(t.present);
  EXPECT_EQ(t.offset, (std::array<float, 2>{0.5f, 0.0f}));
  EXPECT_EQ(t.scale, (std::array<float, 2>{1.0f, 1.0f}));
  const api::Material* rot = by_name(*r, "Rotation");
  ASSERT_NE(rot, nullptr);
  EXPECT_FLOAT_EQ(rot->texture(api::TextureSlot::BaseColor).transform.rotation,
                  0.39269908169872414f);
  ASSERT_FALSE(r->samplers.empty());
  EXPECT_EQ(r->samplers[0].wrap_s, api::SamplerSpec::kClampToEdge);
  EXPECT_EQ(r->samplers[0].min_filter, api::SamplerSpec::kLinear);
}

fs::path validator(const fs::path& dir) {
  return dir / "glTF-Validator-tests" / "test";
}

TEST(GltfAssets, ValidatorIorOutOfRangeIsRejected) {
  REQUIRE_ASSETS(dir);
  const fs::path file = validator(dir) / "ext/KHR_materials_ior/data/material/out_of_range.gltf";
  auto r = api::load_gltf(upload_for(file), api::Limits{});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::InvalidGltf);
  EXPECT_EQ(r.error().pointer, "/materials/0/extensions/KHR_materials_ior/ior");
  EXPECT_NE(r.error().detail.find("-0.5"), std::string::npos) << r.error().detail;
}

TEST(GltfAssets, ValidatorIorValidLoadsWithZeroTwoAndDefault) {
  REQUIRE_ASSETS(dir);
  const fs::path file = validator(dir) / "ext/KHR_materials_ior/data/material/valid.gltf";
  auto r = api::load_gltf(upload_for(file), api::Limits{});
  ASSERT_TRUE(r.ok()) << r.error().detail;
  std::vector<double> iors;
  for (const auto& m : r->materials) iors.push_back(m.ior);
  std::sort(iors.begin(), iors.end());
  EXPECT_EQ(iors, (std::vector<double>{0.0, 1.5, 2.0}));
}

TEST(GltfAssets, ValidatorClearcoatAndTextureTransformValidFilesLoad) {
  REQUIRE_ASSETS(dir);
  auto cc = api::load_gltf(
      upload_for(validator(dir) / "ext/KHR_materials_clearcoat/data/material/valid.gltf"),
      api::Limits{});
  ASSERT_TRUE(cc.ok()) << cc.error().detail;
  const api::Material& m = cc->materials.at(0);
  EXPECT_FLOAT_EQ(m.clearcoat, 0.5f);
  EXPECT_FLOAT_EQ(m.clearcoat_roughness, 1.0f);
  EXPECT_FLOAT_EQ(m.texture(api::TextureSlot::ClearcoatNormal).scale, 1.5f);
  // Its textures have no source image: the slots are dropped with texture_missing.
  EXPECT_FALSE(m.texture(api::TextureSlot::ClearcoatNormal).present());
  bool missing = false;
  for (const auto& w : m.warnings) missing |= w.code == "texture_missing";
  EXPECT_TRUE(missing);

  auto tt = api::load_gltf(
      upload_for(validator(dir) / "ext/KHR_texture_transform/data/textureInfo/valid.gltf"),
      api::Limits{});
  ASSERT_TRUE(tt.ok()) << tt.error().detail;
  const auto& t = tt->materials.at(0).texture(api::TextureSlot::Emissive).transform;
  EXPECT_TRUE(t.present);
  EXPECT_EQ(t.offset, (std::array<float, 2>{0.0f, 1.0f}));
  EXPECT_FLOAT_EQ(t.rotation, 1.57079632679f);
  EXPECT_EQ(t.scale, (std::array<float, 2>{0.5f, 0.5f}));
  EXPECT_EQ(t.tex_coord, 1);
}

TEST(GltfAssets, ValidatorOutOfRangeFactorsAreRejected) {
  REQUIRE_ASSETS(dir);
  for (const char* file :
       {"ext/KHR_materials_specular/data/material/out_of_range.gltf",
        "ext/KHR_materials_emissive_strength/data/material/out_of_range.gltf",
        "base/data/material/unresolved_basecolor.gltf",
        "base/data/material/unresolved_emissive.gltf", "base/data/material/unresolved_mr.gltf",
        "base/data/material/unresolved_normal.gltf",
        "base/data/material/unresolved_occlusion.gltf"}) {
    SCOPED_TRACE(file);
    auto r = api::load_gltf(upload_for(validator(dir) / file), api::Limits{});
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::InvalidGltf) << r.error().detail;
    EXPECT_FALSE(r.error().pointer.empty());
  }
}

// Every validator file: a value or an ApiError, never a crash; files with GLB_* errors in their
// report are MalformedUpload.
TEST(GltfAssets, ValidatorFilesLoadOrFailAndGlbErrorsAreMalformedUpload) {
  REQUIRE_ASSETS(dir);
  int glb_error_files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(validator(dir))) {
    const fs::path file = entry.path();
    const std::string ext = file.extension().string();
    if (ext != ".glb" && ext != ".gltf") continue;
    SCOPED_TRACE(file.string());
    auto r = api::load_gltf(upload_for(file), api::Limits{});

    const fs::path report_path = file.string() + ".report.json";
    if (!fs::exists(report_path)) continue;
    const auto report = nlohmann::json::parse(test::read_file(report_path.string()));
    const int errors = report["issues"]["numErrors"].get<int>();
    bool glb_error = false;
    for (const auto& msg : report["issues"]["messages"]) {
      if (msg.value("severity", 1) == 0 && msg.value("code", "").rfind("GLB_", 0) == 0)
        glb_error = true;
    }
    if (errors > 0 && glb_error && file.parent_path().filename() == "glb") {
      ++glb_error_files;
      ASSERT_FALSE(r.ok()) << "loaded a GLB the validator rejects";
      EXPECT_EQ(r.error().code, ErrorCode::MalformedUpload) << r.error().detail;
    }
  }
  EXPECT_GE(glb_error_files, 15);
}

}  // namespace
