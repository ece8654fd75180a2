// The output formats on real renders (lavapipe): lossless WebP is the PNG's pixels exactly, with
// alpha only for a transparent background, on a sheet and on each image of layout=json; lossy
// formats stay close to it.
#include <webp/decode.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "e2e_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using swatchd::e2e::RealServer;
using swatchd::test::GltfBuilder;

std::string glass_and_gold() {
  GltfBuilder b;
  b.material("gold").base_color(1, 0.77, 0.34).metallic(1).roughness(0.3);
  b.material("dark glass").base_color(0.02, 0.02, 0.02).metallic(0).roughness(0.05);
  return b.glb();
}

std::string render(RealServer& s, const std::string& query) {
  auto res = s.client()->Post("/v1/swatches?size=48&ior=1.5,2.4&" + query, glass_and_gold(),
                              "model/gltf-binary");
  EXPECT_TRUE(res);
  if (!res) return {};
  EXPECT_EQ(res->status, 200) << query << ": " << res->body;
  return res->body;
}

// The PNG's 8-bit RGBA as sent (OIIO's libpng reader, straight alpha).
std::vector<std::uint8_t> png_rgba(const std::string& png) {
  auto img = swatchd::e2e::decode(png);
  std::vector<std::uint8_t> out;
  if (!img) return out;
  EXPECT_EQ(img->channels, 4);
  for (float v : img->pixels) out.push_back(std::uint8_t(std::lround(v * 255.0f)));
  return out;
}

std::vector<std::uint8_t> webp_rgba(const std::string& webp, bool& has_alpha) {
  const auto* data = reinterpret_cast<const std::uint8_t*>(webp.data());
  WebPBitstreamFeatures f;
  EXPECT_EQ(WebPGetFeatures(data, webp.size(), &f), VP8_STATUS_OK);
  has_alpha = f.has_alpha;
  std::vector<std::uint8_t> out(std::size_t(f.width) * f.height * 4);
  EXPECT_NE(WebPDecodeRGBAInto(data, webp.size(), out.data(), out.size(), f.width * 4), nullptr);
  return out;
}

std::size_t differing_bytes(const std::vector<std::uint8_t>& a,
                            const std::vector<std::uint8_t>& b) {
  if (a.size() != b.size()) return std::max(a.size(), b.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < a.size(); ++i) n += a[i] != b[i];
  return n;
}

TEST(E2eFormat, LosslessWebpSheetIsThePngsPixelsExactly) {
  RealServer s;
  for (const std::string background : {"checker", "transparent", "%23203040"}) {
    SCOPED_TRACE(background);
    const auto png = png_rgba(render(s, "background=" + background));
    bool alpha = false;
    const auto webp = webp_rgba(render(s, "background=" + background + "&format=webp"), alpha);
    ASSERT_EQ(png.size(), std::size_t(96) * 96 * 4);
    EXPECT_EQ(alpha, background == "transparent");
    EXPECT_EQ(differing_bytes(png, webp), 0u);
  }
}

TEST(E2eFormat, EachJsonImageIsLosslessWebpOfItsSwatch) {
  RealServer s;
  const auto png = nlohmann::json::parse(render(s, "layout=json&background=transparent"));
  const auto webp =
      nlohmann::json::parse(render(s, "layout=json&background=transparent&format=webp"));
  ASSERT_EQ(png["swatches"].size(), 4u);
  ASSERT_EQ(webp["swatches"].size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    SCOPED_TRACE(i);
    EXPECT_EQ(webp["swatches"][i]["image"]["media_type"], "image/webp");
    bool alpha = false;
    const auto w = webp_rgba(
        swatchd::e2e::base64_decode(webp["swatches"][i]["image"]["base64"].get<std::string>()),
        alpha);
    const auto p = png_rgba(
        swatchd::e2e::base64_decode(png["swatches"][i]["image"]["base64"].get<std::string>()));
    EXPECT_TRUE(alpha);
    EXPECT_EQ(differing_bytes(p, w), 0u);
  }
}

TEST(E2eFormat, LossyWebpAndJpegStayCloseToThePng) {
  RealServer s;
  const auto png = png_rgba(render(s, "background=checker"));
  bool alpha = true;
  const auto lossy = webp_rgba(render(s, "background=checker&format=webp&webp_quality=80"), alpha);
  EXPECT_FALSE(alpha);
  ASSERT_EQ(lossy.size(), png.size());
  double sum = 0;
  for (std::size_t i = 0; i < png.size(); ++i) sum += std::abs(int(png[i]) - int(lossy[i]));
  const double mean = sum / double(png.size());
  EXPECT_GT(mean, 0.0) << "webp_quality=80 came back exact";
  EXPECT_LT(mean, 8.0);

  auto jpeg = swatchd::e2e::decode(render(s, "background=checker&format=jpeg"));
  ASSERT_TRUE(jpeg);
  ASSERT_EQ(jpeg->channels, 3);
  ASSERT_EQ(jpeg->width, 96);
  double jsum = 0;
  for (std::size_t i = 0; i < std::size_t(96) * 96; ++i)
    for (int c = 0; c < 3; ++c)
      jsum += std::abs(int(png[i * 4 + c]) - std::lround(jpeg->pixels[i * 3 + c] * 255.0f));
  EXPECT_LT(jsum / (96.0 * 96 * 3), 8.0);
}

}  // namespace
