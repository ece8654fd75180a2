// End to end: the real HttpServer + SwatchService + Vulkan renderer (lavapipe here) on a loopback
// ephemeral port, driven by a real httplib::Client. Uploads are generated with GltfBuilder; the
// Khronos samples of ../shared are uploaded when SWATCHD_SHARED_DIR exists.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "e2e_support.hpp"
#include "tests/support/gltf_fixtures.hpp"
#include "tests/support/test_env.hpp"

namespace {

using swatchd::e2e::contains;
using swatchd::e2e::decode;
using swatchd::e2e::json;
using swatchd::e2e::problem_of;
using swatchd::e2e::px;
using swatchd::e2e::RealServer;
using swatchd::e2e::split_list;
using swatchd::test::GltfBuilder;
using swatchd::test::make_png;

constexpr const char* kPngMagic = "\x89PNG\r\n\x1a\n";

double f0_of(double ior) {
  if (ior == 0) return 1.0;
  const double r = (ior - 1) / (ior + 1);
  return r * r;
}

// 200, image/png, a PNG of w x h: the decoded image.
std::optional<swatchd::server::DecodedImage> expect_png(const httplib::Result& res, int w, int h) {
  EXPECT_TRUE(res) << httplib::to_string(res.error());
  if (!res) return std::nullopt;
  EXPECT_EQ(res->status, 200) << res->body;
  if (res->status != 200) return std::nullopt;
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(res->body.rfind(kPngMagic, 0), 0u) << "body is not a PNG";
  auto img = decode(res->body);
  if (!img) return std::nullopt;
  EXPECT_EQ(img->width, w);
  EXPECT_EQ(img->height, h);
  EXPECT_EQ(img->channels, 4);
  return img;
}

// Two materials, one of them textured with an embedded (bufferView) PNG.
GltfBuilder textured_builder() {
  GltfBuilder b;
  const int img = b.image_embedded(make_png(4, 4, 30, 200, 90));
  b.material("gold").base_color(1, 0.77, 0.34, 1).metallic(1).roughness(0.3);
  b.material("textured").base_color_texture(b.texture(img)).metallic(0).roughness(0.5);
  return b;
}

// ---- uploads ---------------------------------------------------------------------------------

TEST(E2eUpload, GlbWithBinChunkRendersPng) {
  RealServer s;
  const GltfBuilder b = textured_builder();
  auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5", b.glb(), "model/gltf-binary");
  // 2 materials x 1 IOR: a 32 x 64 sheet.
  expect_png(res, 32, 64);
}

TEST(E2eUpload, GltfWithDataUrisRendersPng) {
  RealServer s;
  GltfBuilder b = textured_builder();
  const int img = b.image_data_uri(make_png(2, 2, 255, 0, 0));
  b.material("data-uri texture").base_color_texture(b.texture(img));
  const std::string doc = b.gltf_json();
  ASSERT_NE(doc.find("data:application/octet-stream;base64,"), std::string::npos);
  ASSERT_NE(doc.find("data:image/png;base64,"), std::string::npos);
  auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5", doc, "model/gltf+json");
  expect_png(res, 32, 96);
}

TEST(E2eUpload, MultipartGltfWithBinAndPngPartsRendersPng) {
  RealServer s;
  GltfBuilder b;
  // The binary buffer (holding an embedded PNG) becomes the external "scene.bin" part...
  const int embedded = b.image_embedded(make_png(4, 4, 10, 20, 250));
  // ... and a second image is the external "textures/wood.png" part.
  const int external = b.image_external("textures/wood.png", make_png(4, 4, 160, 110, 60));
  b.material("from bin").base_color_texture(b.texture(embedded)).roughness(0.4).metallic(0);
  b.material("from png").base_color_texture(b.texture(external)).roughness(0.6).metallic(0);
  b.patch("/buffers/0/uri", "scene.bin");
  b.resource("scene.bin", b.binary());
  const std::string doc = b.gltf_json();
  ASSERT_EQ(doc.find("data:"), std::string::npos) << "every resource must be an external part";

  httplib::MultipartFormDataItems items = {{"gltf", doc, "scene.gltf", "model/gltf+json"}};
  for (const auto& [name, bytes] : b.resources())
    items.push_back(
        {"res_" + std::to_string(items.size()), bytes, name, "application/octet-stream"});
  ASSERT_EQ(items.size(), 3u);
  auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5", items);
  expect_png(res, 32, 64);
  if (res) {
    // Nothing was missing: no warning about absent images or buffers.
    EXPECT_FALSE(res->has_header("Swatch-Warnings")) << res->get_header_value("Swatch-Warnings");
  }
}

// ---- sheet geometry --------------------------------------------------------------------------

TEST(E2eSheet, ThreeMaterialsByFourIorsIs128By96WithGridHeaders) {
  RealServer s;
  GltfBuilder b;
  b.material("white").base_color(0.9, 0.9, 0.9).metallic(0).roughness(0.5);
  b.material("black glass").base_color(0.02, 0.02, 0.02).metallic(0).roughness(0.05);
  b.material("gold").base_color(1, 0.77, 0.34).metallic(1).roughness(0.3);
  auto res =
      s.client()->Post("/v1/swatches?size=32&ior=1.0,1.33,1.5,2.42", b.glb(), "model/gltf-binary");
  expect_png(res, 128, 96);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->get_header_value("Swatch-Grid-Rows"), "3");
  EXPECT_EQ(res->get_header_value("Swatch-Grid-Columns"), "4");
  EXPECT_EQ(res->get_header_value("Swatch-Cell-Size"), "32");
  const auto iors = split_list(res->get_header_value("Swatch-Iors"));
  ASSERT_EQ(iors.size(), 4u) << res->get_header_value("Swatch-Iors");
  const double want[] = {1.0, 1.33, 1.5, 2.42};
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(std::stod(iors[i]), want[i]) << iors[i];
  EXPECT_EQ(split_list(res->get_header_value("Swatch-Materials")),
            (std::vector<std::string>{"0", "1", "2"}));
}

TEST(E2eSheet, MaterialSelectionOrdersTheRows) {
  RealServer s;
  GltfBuilder b;
  b.materials(3);
  auto res = s.client()->Post("/v1/swatches?size=16&ior=1.5,2&material=2,m0", b.gltf_json(),
                              "model/gltf+json");
  expect_png(res, 32, 32);
  ASSERT_TRUE(res);
  EXPECT_EQ(res->get_header_value("Swatch-Materials"), "2,0");
}

TEST(E2eSheet, SingleSwatchSheetIsExactlySizeBySize) {
  RealServer s;
  GltfBuilder b;
  b.material("one").base_color(0.5, 0.5, 0.5).metallic(0).roughness(0.5);
  for (int size : {16, 48}) {
    SCOPED_TRACE("size=" + std::to_string(size));
    auto res = s.client()->Post("/v1/swatches?layout=sheet&ior=1.5&size=" + std::to_string(size),
                                b.glb(), "model/gltf-binary");
    expect_png(res, size, size);
    ASSERT_TRUE(res);
    EXPECT_EQ(res->get_header_value("Swatch-Grid-Rows"), "1");
    EXPECT_EQ(res->get_header_value("Swatch-Grid-Columns"), "1");
    EXPECT_EQ(res->get_header_value("Swatch-Cell-Size"), std::to_string(size));
  }
}

// ---- the JSON manifest -----------------------------------------------------------------------

TEST(E2eJson, ManifestHasEverySwatchWithMaterialIorF0AndDecodableImage) {
  RealServer s;
  GltfBuilder b;
  b.material("red").base_color(1, 0, 0).metallic(0).roughness(0.4);
  b.material("blue").base_color(0, 0, 1).metallic(0).roughness(0.2).ior(1.7);
  const std::vector<double> iors = {0, 1, 1.0000001, 1.5, 2.42};
  auto res = s.client()->Post("/v1/swatches?size=16&layout=json&ior=0,1,1.0000001,1.5,2.42",
                              b.gltf_json(), "model/gltf+json");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  const json m = json::parse(res->body, nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  ASSERT_TRUE(m.contains("grid") && m.contains("swatches")) << m.dump().substr(0, 400);
  EXPECT_EQ(m["grid"].value("rows", 0), 2);
  EXPECT_EQ(m["grid"].value("columns", 0), 5);
  EXPECT_EQ(m["grid"].value("cell_size", 0), 16);
  EXPECT_TRUE(m.contains("warnings") && m["warnings"].is_array());
  const json& sw = m["swatches"];
  ASSERT_TRUE(sw.is_array());
  ASSERT_EQ(sw.size(), 10u);
  const char* names[] = {"red", "blue"};
  for (const json& e : sw) {
    SCOPED_TRACE(e.dump().substr(0, 200));
    const int row = e.value("row", -1), col = e.value("column", -1);
    ASSERT_TRUE(row >= 0 && row < 2 && col >= 0 && col < 5);
    EXPECT_EQ(e["material"].value("index", -1), row);
    EXPECT_EQ(e["material"].value("name", ""), names[row]);
    ASSERT_TRUE(e["ior"].is_number());
    const double ior = e["ior"].get<double>();
    EXPECT_EQ(ior, iors[col]);
    ASSERT_TRUE(e["f0"].is_number());
    const double f0 = e["f0"].get<double>();
    EXPECT_DOUBLE_EQ(f0, f0_of(ior));
    if (ior == 0) {
      EXPECT_EQ(f0, 1.0);
      EXPECT_EQ(e.value("ior_mode", ""), "infinite");
    } else {
      EXPECT_EQ(e.value("ior_mode", ""), "finite");
    }
    EXPECT_TRUE(e.contains("warnings") && e["warnings"].is_array());
    EXPECT_EQ(e["image"].value("media_type", ""), "image/png");
    const std::string png = swatchd::e2e::base64_decode(e["image"].value("base64", ""));
    ASSERT_EQ(png.rfind(kPngMagic, 0), 0u);
    auto img = decode(png);
    ASSERT_TRUE(img);
    EXPECT_EQ(img->width, 16);
    EXPECT_EQ(img->height, 16);
  }
  // 1 + 1e-7: f0 is tiny but not 0 (computed in double).
  EXPECT_GT(sw[2]["f0"].get<double>(), 0.0);
  EXPECT_LT(sw[2]["f0"].get<double>(), 1e-13);
}

// ---- EXR: the furnace centre is f0 --------------------------------------------------------------

TEST(E2eExr, CentreOfSmoothBlackDielectricInWhiteFurnaceIsF0) {
  RealServer s;
  GltfBuilder b;
  b.material("black mirror").base_color(0, 0, 0).metallic(0).roughness(0);
  const std::vector<double> iors = {0, 1.0, 1.33, 1.5, 2.42, 4.0};
  const int size = 32;
  auto res = s.client()->Post(
      "/v1/swatches?format=exr&environment=white&background=transparent&size=32"
      "&ior=0,1.0,1.33,1.5,2.42,4.0",
      b.glb(), "model/gltf-binary");
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/x-exr");
  auto img = decode(res->body);
  ASSERT_TRUE(img);
  ASSERT_EQ(img->width, size * static_cast<int>(iors.size()));
  ASSERT_EQ(img->height, size);
  ASSERT_GE(img->channels, 4);
  for (std::size_t c = 0; c < iors.size(); ++c) {
    const int x = static_cast<int>(c) * size + size / 2, y = size / 2;
    const double f0 = f0_of(iors[c]);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(px(*img, x, y, k), f0, 1e-3) << "ior " << iors[c] << " channel " << k;
    EXPECT_NEAR(px(*img, x, y, 3), 1.0, 1e-3) << "ior " << iors[c];
    // Transparent background: the corner of the cell has alpha 0 (and, premultiplied, no colour).
    EXPECT_EQ(px(*img, static_cast<int>(c) * size, 0, 3), 0.0f) << "ior " << iors[c];
    std::printf("[E2eExr] ior %-5g centre %.5f (f0 %.5f)\n", iors[c], px(*img, x, y, 0), f0);
  }
}

// ---- backgrounds -----------------------------------------------------------------------------

TEST(E2eBackground, HexColourIsExactInTheCornerPixel) {
  RealServer s;
  GltfBuilder b;
  b.material("grey").base_color(0.5, 0.5, 0.5).metallic(0).roughness(0.5);
  auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5&background=%23ff0000", b.glb(),
                              "model/gltf-binary");
  auto img = expect_png(res, 32, 32);
  ASSERT_TRUE(img);
  for (auto [x, y] : {std::pair{0, 0}, std::pair{31, 0}, std::pair{0, 31}, std::pair{31, 31}}) {
    EXPECT_EQ(std::lround(px(*img, x, y, 0) * 255), 255) << x << "," << y;
    EXPECT_EQ(std::lround(px(*img, x, y, 1) * 255), 0) << x << "," << y;
    EXPECT_EQ(std::lround(px(*img, x, y, 2) * 255), 0) << x << "," << y;
    EXPECT_EQ(std::lround(px(*img, x, y, 3) * 255), 255) << x << "," << y;
  }
}

TEST(E2eBackground, TransparentCornerHasAlphaZero) {
  RealServer s;
  GltfBuilder b;
  b.material("grey").base_color(0.5, 0.5, 0.5).metallic(0).roughness(0.5);
  auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5&background=transparent", b.glb(),
                              "model/gltf-binary");
  auto img = expect_png(res, 32, 32);
  ASSERT_TRUE(img);
  EXPECT_EQ(px(*img, 0, 0, 3), 0.0f);
  EXPECT_EQ(px(*img, 31, 31, 3), 0.0f);
  EXPECT_EQ(std::lround(px(*img, 16, 16, 3) * 255), 255) << "the sphere is opaque";
}

// ---- headers ---------------------------------------------------------------------------------

TEST(E2eHeaders, ServerTimingHasParseRenderTonemapEncode) {
  RealServer s;
  GltfBuilder b;
  b.materials(2);
  auto res = s.client()->Post("/v1/swatches?size=16&ior=1.5", b.glb(), "model/gltf-binary");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const std::string timing = res->get_header_value("Server-Timing");
  const auto entries = swatchd::e2e::server_timing_entries(timing);
  for (const char* name : {"parse", "render", "tonemap", "encode"}) {
    auto it = std::find_if(entries.begin(), entries.end(),
                           [&](const auto& e) { return e.first == name; });
    ASSERT_NE(it, entries.end()) << name << " missing from '" << timing << "'";
    EXPECT_GE(it->second, 0.0) << name << " has no dur in '" << timing << "'";
  }
  std::printf("[E2eHeaders] Server-Timing: %s\n", timing.c_str());
}

// ---- routes ----------------------------------------------------------------------------------

TEST(E2eRoutes, HealthzReadyzAndInfoWithTheRealDevice) {
  RealServer s;
  auto health = s.client()->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(json::parse(health->body, nullptr, false), json({{"status", "ok"}}));
  auto ready = s.client()->Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 200);
  EXPECT_EQ(json::parse(ready->body, nullptr, false), json({{"status", "ready"}}));

  auto info = s.client()->Get("/v1/info");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, 200);
  EXPECT_EQ(info->get_header_value("Content-Type"), "application/json");
  const json j = json::parse(info->body, nullptr, false);
  ASSERT_FALSE(j.is_discarded());
  ASSERT_TRUE(j.contains("device") && j["device"].is_object()) << j.dump();
  const std::string device = j["device"].value("name", "");
  EXPECT_FALSE(device.empty());
  if (device.find("llvmpipe") == std::string::npos)
    std::printf("[E2eRoutes] note: device is '%s', not lavapipe's llvmpipe\n", device.c_str());
  else
    std::printf("[E2eRoutes] device: %s, driver %s\n", device.c_str(),
                j["device"].value("driver", "").c_str());
  ASSERT_TRUE(j.contains("environments") && j["environments"].is_array());
  for (const char* env : {"studio", "white", "sky"})
    EXPECT_NE(std::find(j["environments"].begin(), j["environments"].end(), env),
              j["environments"].end())
        << env;
}

// ---- warnings --------------------------------------------------------------------------------

TEST(E2eWarnings, BinUsedOnlyByMeshesMayBeLeftOut) {
  RealServer s;
  GltfBuilder b;
  b.material("painted").base_color(0.2, 0.6, 0.3).metallic(0).roughness(0.5);
  b.mesh_with_external_buffer("mesh.bin", 36);  // no bytes: the .bin is not uploaded
  httplib::MultipartFormDataItems items = {
      {"gltf", b.gltf_json(), "scene.gltf", "model/gltf+json"}};
  auto res = s.client()->Post("/v1/swatches?size=16&ior=1.5", items);
  expect_png(res, 16, 16);
  ASSERT_TRUE(res);
  EXPECT_TRUE(
      contains(split_list(res->get_header_value("Swatch-Warnings")), "mesh_buffers_not_needed"))
      << res->get_header_value("Swatch-Warnings");
  // The same .gltf as a plain model/gltf+json body.
  auto plain = s.client()->Post("/v1/swatches?size=16&ior=1.5", b.gltf_json(), "model/gltf+json");
  expect_png(plain, 16, 16);
  ASSERT_TRUE(plain);
  EXPECT_TRUE(
      contains(split_list(plain->get_header_value("Swatch-Warnings")), "mesh_buffers_not_needed"))
      << plain->get_header_value("Swatch-Warnings");
}

GltfBuilder ior_with_unlit() {
  GltfBuilder b;
  b.material("flat").base_color(0.8, 0.1, 0.1).ior(1.8).unlit();
  b.use_extension("KHR_materials_ior").use_extension("KHR_materials_unlit");
  return b;
}

TEST(E2eWarnings, IorWithUnlitRendersWithWarningInHeaderAndManifest) {
  RealServer s;
  const GltfBuilder b = ior_with_unlit();
  auto res = s.client()->Post("/v1/swatches?size=16", b.glb(), "model/gltf-binary");
  expect_png(res, 16, 16);
  ASSERT_TRUE(res);
  EXPECT_TRUE(contains(split_list(res->get_header_value("Swatch-Warnings")), "ior_with_unlit"))
      << res->get_header_value("Swatch-Warnings");

  auto js = s.client()->Post("/v1/swatches?size=16&layout=json", b.glb(), "model/gltf-binary");
  ASSERT_TRUE(js);
  ASSERT_EQ(js->status, 200) << js->body;
  const json m = json::parse(js->body, nullptr, false);
  ASSERT_FALSE(m.is_discarded());
  ASSERT_EQ(m["swatches"].size(), 1u);
  // ior=material: the material's own 1.8 is the column.
  EXPECT_DOUBLE_EQ(m["swatches"][0].value("ior", 0.0), 1.8);
  bool found = false;
  auto scan = [&](const json& warnings) {
    for (const json& w : warnings) {
      if (w.value("code", "") != "ior_with_unlit") continue;
      found = true;
      EXPECT_FALSE(w.value("detail", "").empty());
      EXPECT_EQ(w.value("pointer", ""), "/materials/0/extensions/KHR_materials_ior");
    }
  };
  scan(m["warnings"]);
  scan(m["swatches"][0]["warnings"]);
  EXPECT_TRUE(found) << m.dump().substr(0, 600);
}

TEST(E2eWarnings, StrictTurnsTheWarningInto422) {
  RealServer s;
  auto res = s.client()->Post("/v1/swatches?size=16&strict=true", ior_with_unlit().glb(),
                              "model/gltf-binary");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 422);
  const json p = problem_of(res);
  EXPECT_EQ(p.value("code", ""), "strict_warning");
  EXPECT_NE(p.value("detail", "").find("ior_with_unlit"), std::string::npos) << p.dump();
  EXPECT_EQ(p.value("field", ""), "strict");
  EXPECT_EQ(p.value("pointer", ""), "/materials/0/extensions/KHR_materials_ior");
  // strict=false (explicit) still renders.
  auto lax = s.client()->Post("/v1/swatches?size=16&strict=false", ior_with_unlit().glb(),
                              "model/gltf-binary");
  expect_png(lax, 16, 16);
}

// ---- image decoding and environment uploads -----------------------------------------------------

// server::decode_image ("for tests and tools") must read the PNG and EXR the server itself sent.
TEST(E2eImageIo, DecodeImageReadsTheServersOwnPngAndExr) {
  RealServer s;
  GltfBuilder b;
  b.material("grey").base_color(0.5, 0.5, 0.5).metallic(0).roughness(0.5);
  for (const char* format : {"png", "exr"}) {
    SCOPED_TRACE(format);
    auto res = s.client()->Post(std::string("/v1/swatches?size=16&ior=1.5&format=") + format,
                                b.glb(), "model/gltf-binary");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    auto img = swatchd::server::decode_image(res->body);
    ASSERT_TRUE(img) << "server::decode_image: " << img.error().detail;
    EXPECT_EQ(img->width, 16);
    EXPECT_EQ(img->height, 16);
    EXPECT_EQ(img->channels, 4);
  }
}

// A uniform Radiance .hdr of w x h, flat (not run-length) scanlines, every pixel RGBE
// (128, 128, 128, 129): radiance ~1.
std::string uniform_hdr(int w, int h) {
  std::string out = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(h) + " +X " +
                    std::to_string(w) + "\n";
  for (int i = 0; i < w * h; ++i) out += std::string("\x80\x80\x80\x81", 4);
  return out;
}

TEST(E2eEnvironment, UploadedHdrLightsTheSwatch) {
  RealServer s;
  GltfBuilder b;
  b.material("black mirror").base_color(0, 0, 0).metallic(0).roughness(0);
  httplib::MultipartFormDataItems items = {
      {"gltf", b.gltf_json(), "scene.gltf", "model/gltf+json"},
      {"environment", uniform_hdr(16, 8), "uniform.hdr", "image/vnd.radiance"}};
  auto res = s.client()->Post(
      "/v1/swatches?size=16&ior=0&environment=upload&format=exr&background=transparent", items);
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  ASSERT_EQ(res->status, 200) << res->body;
  auto img = decode(res->body);
  ASSERT_TRUE(img);
  // ior 0: f0 = 1, a perfect mirror of a uniform map of radiance ~1.
  EXPECT_NEAR(px(*img, 8, 8, 0), 1.0, 0.02);
}

// ---- the Khronos samples of ../shared --------------------------------------------------------

std::vector<std::filesystem::path> khronos_glbs(const std::string& shared) {
  namespace fs = std::filesystem;
  std::vector<fs::path> glbs;
  std::error_code ec;
  for (const auto& model : fs::directory_iterator(fs::path(shared) / "assets" / "gltf", ec)) {
    const fs::path dir = model.path() / "glTF-Binary";
    if (!fs::is_directory(dir, ec)) continue;
    for (const auto& f : fs::directory_iterator(dir, ec))
      if (f.path().extension() == ".glb") glbs.push_back(f.path());
  }
  std::sort(glbs.begin(), glbs.end());
  return glbs;
}

// The JSON chunk of a GLB (the first chunk), parsed; discarded on any inconsistency.
json glb_json(const std::string& glb) {
  auto le32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i)
      v |= std::uint32_t(static_cast<unsigned char>(glb[at + i])) << (8 * i);
    return v;
  };
  if (glb.size() < 20) return json::value_t::discarded;
  const std::uint32_t length = le32(12);
  if (length > glb.size() - 20) return json::value_t::discarded;
  return json::parse(glb.substr(20, length), nullptr, false);
}

TEST(E2eShared, EveryKhronosGlbSampleRendersOrIsRefusedWithAProblem) {
  const auto shared = swatchd::test::shared_dir();
  if (!shared) GTEST_SKIP() << swatchd::test::kNoSharedDir;
  const auto glbs = khronos_glbs(*shared);
  ASSERT_FALSE(glbs.empty()) << "no glTF-Binary/*.glb under " << *shared << "/assets/gltf";
  RealServer s;
  int rendered = 0;
  for (const auto& path : glbs) {
    SCOPED_TRACE(path.string());
    const std::string bytes = swatchd::test::read_file(path.string());
    ASSERT_FALSE(bytes.empty());
    auto res = s.client()->Post("/v1/swatches?size=32", bytes, "model/gltf-binary");
    ASSERT_TRUE(res) << httplib::to_string(res.error());
    if (res->status == 200) {
      ++rendered;
      EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
      auto img = decode(res->body);
      ASSERT_TRUE(img);
      const int rows = std::atoi(res->get_header_value("Swatch-Grid-Rows").c_str());
      const int cols = std::atoi(res->get_header_value("Swatch-Grid-Columns").c_str());
      EXPECT_EQ(img->width, 32 * cols);
      EXPECT_EQ(img->height, 32 * rows);
      std::printf("[E2eShared] %-32s 200 %d x %d swatches, warnings: %s\n", path.filename().c_str(),
                  rows, cols, res->get_header_value("Swatch-Warnings").c_str());
    } else {
      EXPECT_EQ(res->status, 422) << res->body;
      const json p = problem_of(res);
      std::printf("[E2eShared] %-32s %d %s: %s\n", path.filename().c_str(), res->status,
                  p.value("code", "").c_str(), p.value("detail", "").c_str());
    }
  }
  EXPECT_GT(rendered, 0);
}

// glTF 2.0 (3.12): a loader that does not support an extension of extensionsRequired must not
// load the asset; docs/rendering.md: extensionsRequired naming something that changes the look
// is 422 unsupported_extension. The renderer implements metallic-roughness plus the extensions
// below (docs/rendering.md, "Extensions"): a sample that requires only those renders (200); any
// other required material extension must be refused, or at the very least named in a warning, never
// rendered silently as if it were not there.
TEST(E2eShared, RequiredExtensionsTheRendererLacksAreRefusedOrWarned) {
  const auto shared = swatchd::test::shared_dir();
  if (!shared) GTEST_SKIP() << swatchd::test::kNoSharedDir;
  const std::vector<std::string> rendered = {
      "KHR_materials_ior",        "KHR_materials_specular",     "KHR_materials_emissive_strength",
      "KHR_materials_unlit",      "KHR_materials_transmission", "KHR_materials_volume",
      "KHR_materials_dispersion", "KHR_materials_clearcoat",    "KHR_materials_iridescence",
      "KHR_materials_sheen",      "KHR_materials_anisotropy"};
  RealServer s;
  int checked = 0;
  for (const auto& path : khronos_glbs(*shared)) {
    const std::string bytes = swatchd::test::read_file(path.string());
    const json doc = glb_json(bytes);
    if (doc.is_discarded() || !doc.contains("extensionsRequired")) continue;
    std::vector<std::string> lacking;
    for (const auto& e : doc["extensionsRequired"])
      if (e.is_string() && e.get<std::string>().rfind("KHR_materials_", 0) == 0 &&
          !contains(rendered, e.get<std::string>()))
        lacking.push_back(e.get<std::string>());
    ++checked;
    if (lacking.empty()) {  // requires only what is drawn: it renders
      auto res = s.client()->Post("/v1/swatches?size=16", bytes, "model/gltf-binary");
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, 200) << path.filename() << ": " << res->body;
      continue;
    }
    SCOPED_TRACE(path.filename().string() + " requires " + lacking.front());
    auto res = s.client()->Post("/v1/swatches?size=16", bytes, "model/gltf-binary");
    ASSERT_TRUE(res);
    const std::string warnings = res->get_header_value("Swatch-Warnings");
    const std::string shown = res->status == 200 ? "warnings: " + warnings : res->body;
    std::printf("[E2eShared] %-28s requires %s -> %d %s\n", path.filename().c_str(),
                lacking.front().c_str(), res->status, shown.c_str());
    if (res->status == 422) {
      EXPECT_EQ(problem_of(res).value("code", ""), "unsupported_extension");
    } else {
      EXPECT_EQ(res->status, 200);
      EXPECT_FALSE(warnings.empty())
          << "rendered without the required " << lacking.front() << " and without a warning";
    }
  }
  if (checked == 0) GTEST_SKIP() << "no sample has extensionsRequired";
}

TEST(E2eShared, IorTestGridAsMultipartWithoutItsBinAndPngRenders23Rows) {
  const auto shared = swatchd::test::shared_dir();
  if (!shared) GTEST_SKIP() << swatchd::test::kNoSharedDir;
  const std::string path = *shared + "/assets/gltf/IORTestGrid/glTF/IORTestGrid.gltf";
  if (!std::filesystem::is_regular_file(path)) GTEST_SKIP() << path << " is absent";
  const std::string doc = swatchd::test::read_file(path);
  RealServer s;
  httplib::MultipartFormDataItems items = {{"gltf", doc, "IORTestGrid.gltf", "model/gltf+json"}};
  auto res = s.client()->Post("/v1/swatches?size=32", items);
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Swatch-Grid-Rows"), "23");
  EXPECT_EQ(res->get_header_value("Swatch-Grid-Columns"), "1");
  auto img = decode(res->body);
  ASSERT_TRUE(img);
  EXPECT_EQ(img->width, 32);
  EXPECT_EQ(img->height, 23 * 32);
  std::printf("[E2eShared] IORTestGrid.gltf 200, iors %s, warnings: %s\n",
              res->get_header_value("Swatch-Iors").c_str(),
              res->get_header_value("Swatch-Warnings").c_str());
}

}  // namespace

// ---- quality ladder through the API ----------------------------------------------------------

namespace {

TEST(E2eQuality, InfoListsThePresetsFastestFirstWithTheirParameters) {
  RealServer s;
  auto info = s.client()->Get("/v1/info");
  ASSERT_TRUE(info);
  const json j = json::parse(info->body, nullptr, false);
  ASSERT_TRUE(j.contains("quality")) << j.dump();
  EXPECT_EQ(j["quality"]["default"], "preview");
  const auto& presets = j["quality"]["presets"];
  ASSERT_EQ(presets.size(), 5u);
  const char* names[] = {"draft", "preview", "balanced", "final", "reference"};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(presets[i]["name"], names[i]);
    for (const char* key : {"integrator", "samples", "aa", "env_width", "precision"})
      EXPECT_TRUE(presets[i].contains(key)) << names[i] << " lacks " << key;
  }
  // draft: a deprecated alias of preview, and the listing says so.
  EXPECT_TRUE(presets[0].contains("deprecated")) << presets[0].dump();
  EXPECT_EQ(presets[0]["env_width"], presets[1]["env_width"]);
  EXPECT_EQ(presets[0]["lighting"], presets[1]["lighting"]);
  EXPECT_FALSE(presets[1].contains("deprecated"));
}

TEST(E2eQuality, EveryPresetAndAKnobOverrideRender) {
  RealServer s;
  GltfBuilder b;
  b.material("grey").base_color(0.8, 0.8, 0.8, 1).metallic(0).roughness(0.3);
  const std::string doc = b.gltf_json();
  for (const char* q : {"quality=draft", "quality=preview", "quality=balanced&samples=8",
                        "quality=final&samples=16", "quality=reference&samples=64",
                        "integrator=monte-carlo&samples=8&precision=fp64"}) {
    auto res = s.client()->Post((std::string("/v1/swatches?size=16&") + q).c_str(), doc,
                                "model/gltf+json");
    ASSERT_TRUE(res) << q;
    EXPECT_EQ(res->status, 200) << q << ": " << res->body;
    EXPECT_FALSE(res->get_header_value("Swatch-Quality").empty()) << q;
  }
  auto bad = s.client()->Post("/v1/swatches?size=16&samples=0", doc, "model/gltf+json");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 422);
  EXPECT_NE(bad->body.find("samples"), std::string::npos);
  auto unknown = s.client()->Post("/v1/swatches?size=16&quality=ultra", doc, "model/gltf+json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 422);
  EXPECT_NE(unknown->body.find("draft, preview, balanced, final, reference"), std::string::npos);
}

}  // namespace
