// The Khronos sample assets of ../shared/assets/gltf rendered through the service (parse, texture
// decode, plan, render), every material of each: no error, finite non-negative pixels, and the
// asset-specific properties their READMEs describe. Skipped, saying why, when ../shared is absent.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "server/swatch_service.hpp"
#include "tests/compute/render_fixture.hpp"
#include "tests/support/test_env.hpp"

namespace swatchd::test {
namespace {

namespace fs = std::filesystem;

// The request for one asset file (relative to assets/gltf), or nullopt when it is absent.
std::optional<server::SwatchRequest> asset_request(const std::string& relative) {
  auto dir = shared_dir();
  if (!dir) return std::nullopt;
  const fs::path path = fs::path(*dir) / "assets" / "gltf" / relative;
  if (!fs::exists(path)) return std::nullopt;
  server::SwatchRequest req;
  req.upload = sample_asset_upload(path.string());
  return req;
}

api::Expected<server::RenderedSwatches> render_asset(const std::string& relative,
                                                     api::Params params) {
  auto req = asset_request(relative);
  if (!req) return api::make_error(api::ErrorCode::Internal, "asset missing: " + relative);
  req->params = std::move(params);
  server::ServiceConfig config;
  config.limits.max_swatches = 1024;  // IridescenceDielectricSpheres has 344 materials
  server::SwatchService service(shared_renderer(), config);
  return service.render(*req);
}

class SampleAsset : public ::testing::TestWithParam<const char*> {};

TEST_P(SampleAsset, RendersEveryMaterialFinite) {
  if (!shared_dir()) GTEST_SKIP() << kNoSharedDir;
  auto r = render_asset(GetParam(), {{"size", "32"}, {"quality", "draft"}, {"format", "exr"}});
  ASSERT_TRUE(r) << GetParam() << ": " << r.error().detail;
  ASSERT_EQ(r->images.linear.size(), r->plan.swatches.size());
  ASSERT_EQ(int(r->plan.swatches.size()), int(r->asset.materials.size()));
  for (const auto& img : r->images.linear)
    for (float v : img.rgba) {
      ASSERT_TRUE(std::isfinite(v)) << GetParam();
      ASSERT_GE(v, 0.0f) << GetParam();
    }
}

INSTANTIATE_TEST_SUITE_P(
    Khronos, SampleAsset,
    ::testing::Values("TransmissionRoughnessTest/glTF-Binary/TransmissionRoughnessTest.glb",
                      "TransmissionRoughnessTest/glTF/TransmissionRoughnessTest.gltf",
                      "AttenuationTest/glTF-Binary/AttenuationTest.glb",
                      "SpecularTest/glTF-Binary/SpecularTest.glb",
                      "TransmissionTest/glTF-Binary/TransmissionTest.glb",
                      "ClearCoatTest/glTF-Binary/ClearCoatTest.glb",
                      "EmissiveStrengthTest/glTF-Binary/EmissiveStrengthTest.glb",
                      "UnlitTest/glTF-Binary/UnlitTest.glb",
                      "TextureTransformTest/glTF/TextureTransformTest.gltf",
                      "MetalRoughSpheresNoTextures/glTF-Binary/MetalRoughSpheresNoTextures.glb",
                      "BoxTextured/glTF-Binary/BoxTextured.glb",
                      "BoxTextured/glTF-Embedded/BoxTextured.gltf",
                      "IridescenceSuzanne/glTF-Binary/IridescenceSuzanne.glb",
                      "IORTestGrid/glTF/IORTestGrid.gltf",
                      "IridescenceDielectricSpheres/glTF/IridescenceDielectricSpheres.gltf"),
    [](const ::testing::TestParamInfo<const char*>& info) {
      std::string name = info.param;
      name = name.substr(name.rfind('/') + 1);
      for (char& c : name)
        if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
      return name;
    });

// IORTestGrid's material names encode their parameters: IOR<ior>_<Black|White>_R0_M0_T<t>_S<s>.
// Under uniform white light (physical model), the centre of a smooth black opaque ball reflects
// exactly specular * f0(ior); a white transmissive one (a clear glass ball) shows 1 (the furnace).
TEST(IorTestGrid, NamesEncodeTheExpectedReflectance) {
  if (!shared_dir()) GTEST_SKIP() << kNoSharedDir;
  auto r = render_asset("IORTestGrid/glTF/IORTestGrid.gltf", {{"size", "33"},
                                                              {"environment", "white"},
                                                              {"background", "environment"},
                                                              {"format", "exr"},
                                                              {"bounces", "64"}});
  ASSERT_TRUE(r) << r.error().detail;
  const std::regex name_rule(R"(IOR([0-9.]+)_(Black|White)_R0_M0_T([01])_S([0-9.]+))");
  int checked = 0;
  for (std::size_t i = 0; i < r->plan.swatches.size(); ++i) {
    const auto& m = r->asset.materials[r->plan.swatches[i].material];
    std::smatch g;
    if (!std::regex_match(m.name, g, name_rule)) continue;
    const double ior = std::stod(g[1]);
    const bool white = g[2] == "White";
    const float transmission = std::stof(g[3]), specular = std::stof(g[4]);
    SCOPED_TRACE(m.name);
    EXPECT_NEAR(r->plan.swatches[i].ior, ior, 1e-6);  // the IOR1.5 ones carry no extension: 1.5
    EXPECT_FLOAT_EQ(m.transmission, transmission);
    EXPECT_FLOAT_EQ(m.specular, specular);
    const auto& img = r->images.linear[i];
    const float* c = &img.rgba[(std::size_t(16) * img.width + 16) * 4];
    if (!white && transmission == 0) {
      const double f0 = std::pow((ior - 1) / (ior + 1), 2);
      EXPECT_NEAR(c[1], specular * f0, 2e-3);
    } else if (white && transmission == 1) {
      // specular < 1 lets more into the ball than the outer surface reflects back: still 1.
      EXPECT_NEAR(c[1], 1.0, 5e-3);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 20);
}

TEST(TransmissionRoughnessTest, DefaultIorMaterialUses15) {
  if (!shared_dir()) GTEST_SKIP() << kNoSharedDir;
  auto r = render_asset("TransmissionRoughnessTest/glTF-Binary/TransmissionRoughnessTest.glb",
                        {{"size", "32"}, {"quality", "draft"}});
  ASSERT_TRUE(r) << r.error().detail;
  int found = 0;
  for (const auto& s : r->plan.swatches) {
    const auto& m = r->asset.materials[s.material];
    if (m.name == "Mat_IOR_1.50") {
      EXPECT_DOUBLE_EQ(s.ior, 1.5);
      EXPECT_NEAR(s.f0, 0.04, 1e-12);
      EXPECT_GT(m.transmission, 0.0f);
      ++found;
    }
    const std::regex rule(R"(Mat_IOR_([0-9.]+))");
    std::smatch g;
    if (std::regex_match(m.name, g, rule)) {
      EXPECT_NEAR(s.ior, std::stod(g[1]), 1e-6) << m.name;
    }
  }
  EXPECT_EQ(found, 1);
  // The transmissive materials got the transmission variant, the plain ones not.
  for (std::size_t i = 0; i < r->plan.swatches.size(); ++i) {
    const auto& m = r->asset.materials[r->plan.swatches[i].material];
    const bool transmissive =
        r->images.job_variants[i].find("FEATURE_TRANSMISSION") != std::string::npos;
    EXPECT_EQ(transmissive, m.transmission > 0.0f) << m.name;
  }
}

TEST(SampleAssetPolicy, SpecGlossRequiredIsRefusedNamingIt) {
  if (!shared_dir()) GTEST_SKIP() << kNoSharedDir;
  auto r = render_asset("SpecGlossVsMetalRough/glTF/SpecGlossVsMetalRough.gltf", {{"size", "32"}});
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().detail.find("KHR_materials_pbrSpecularGlossiness"), std::string::npos)
      << r.error().detail;
}

}  // namespace
}  // namespace swatchd::test
