// EXT_texture_webp end to end below the renderer: WebP bytes (made here with OIIO's writer: lossy,
// lossless and with alpha, i.e. the VP8, VP8L and VP8X first chunks) decode to RGBA8; the size
// each declares is refused before decoding like a PNG's; a texture samples the extension's
// source, and its core source when the WebP cannot be decoded and the extension is not required;
// otherwise the same texture_undecodable warning as a broken PNG.
#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <cstring>
#include <stdexcept>

#include "api/gltf_upload.hpp"
#include "server/texture_decode.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace swatchd::server {
namespace {

using test::GltfBuilder;
using test::Json;

// A w x h WebP of one colour (with alpha: the last texel transparent); `lossless` picks VP8L, an
// alpha channel VP8X, else "VP8 ".
std::string make_webp(int w, int h, int channels, bool lossless, std::uint8_t r, std::uint8_t g,
                      std::uint8_t b) {
  std::vector<std::uint8_t> px(std::size_t(w) * h * channels);
  for (std::size_t i = 0; i < px.size(); i += channels) {
    px[i] = r, px[i + 1] = g, px[i + 2] = b;
    if (channels == 4) px[i + 3] = 255;
  }
  if (channels == 4) px.back() = 0;  // one transparent texel: an opaque image would drop alpha
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
  if (channels == 4) spec.alpha_channel = 3;
  if (lossless) spec.attribute("compression", "lossless");
  auto out = OIIO::ImageOutput::create("t.webp", &proxy);
  if (!out || !out->open("t.webp", spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()) ||
      !out->close())
    throw std::runtime_error("encoding a test WebP failed");
  return std::string(bytes.begin(), bytes.end());
}

std::string first_chunk(const std::string& webp) {
  return webp.substr(12, 4);
}

TEST(TextureWebp, LossyLosslessAndAlphaWebpDecodeToRgba8) {
  struct Case {
    int channels;
    bool lossless;
    const char* chunk;
    int tolerance;
  };
  for (const Case& c :
       {Case{3, false, "VP8 ", 6}, Case{3, true, "VP8L", 2}, Case{4, false, "VP8X", 6}}) {
    const std::string webp = make_webp(24, 16, c.channels, c.lossless, 200, 100, 50);
    ASSERT_EQ(first_chunk(webp), c.chunk);
    const auto d = decode_texture_rgba8(webp, 1 << 20, 1024);
    ASSERT_TRUE(d.ok) << c.chunk << ": " << d.reason;
    EXPECT_EQ(d.declared_width, 24);
    EXPECT_EQ(d.declared_height, 16);
    EXPECT_EQ(d.width, 24);
    EXPECT_EQ(d.height, 16);
    ASSERT_EQ(d.rgba.size(), 24u * 16 * 4);
    EXPECT_NEAR(d.rgba[0], 200, c.tolerance) << c.chunk;
    EXPECT_NEAR(d.rgba[1], 100, c.tolerance) << c.chunk;
    EXPECT_NEAR(d.rgba[2], 50, c.tolerance) << c.chunk;
    EXPECT_EQ(d.rgba[3], 255) << c.chunk;
  }
}

// Rewrites the size the first chunk declares (the pixels stay small: a decoder would find out
// only after allocating for the claim).
std::string claiming(std::string webp, std::uint32_t w, std::uint32_t h) {
  auto put = [&](std::size_t at, std::uint32_t v, int bytes) {
    for (int i = 0; i < bytes; ++i) webp[at + i] = char((v >> (8 * i)) & 0xff);
  };
  const std::string chunk = first_chunk(webp);
  if (chunk == "VP8X") {
    put(24, w - 1, 3), put(27, h - 1, 3);
  } else if (chunk == "VP8L") {
    std::uint32_t bits = 0;
    std::memcpy(&bits, webp.data() + 21, 4);  // little-endian host, as the test machine
    bits = (bits & ~0x0fffffffu) | ((w - 1) & 0x3fffu) | (((h - 1) & 0x3fffu) << 14);
    put(21, bits, 4);
  } else {
    put(26, w & 0x3fffu, 2), put(28, h & 0x3fffu, 2);
  }
  return webp;
}

TEST(TextureWebp, TheDeclaredSizeIsRefusedBeforeDecoding) {
  for (const auto& [channels, lossless] : {std::pair{3, false}, {3, true}, {4, false}}) {
    const std::string webp = claiming(make_webp(8, 8, channels, lossless, 1, 2, 3), 16000, 12000);
    SCOPED_TRACE(first_chunk(webp));
    const auto d = decode_texture_rgba8(webp, 4096u * 4096u, 16384);
    EXPECT_FALSE(d.ok);
    EXPECT_EQ(d.code, "texture_too_large");
    EXPECT_EQ(d.declared_width, 16000);
    EXPECT_EQ(d.declared_height, 12000);
    EXPECT_NE(d.reason.find("WebP declares 16000x12000"), std::string::npos) << d.reason;
    EXPECT_TRUE(d.rgba.empty());
  }
  // Over the side limit alone.
  const auto side = decode_texture_rgba8(make_webp(40, 8, 3, true, 1, 2, 3), 1 << 20, 32);
  EXPECT_EQ(side.code, "texture_too_large");
}

TEST(TextureWebp, CorruptWebpIsUndecodableNeverACrash) {
  const std::string good = make_webp(16, 16, 3, false, 10, 20, 30);
  std::string flipped = good;
  for (std::size_t i = 40; i < flipped.size(); ++i) flipped[i] = char(flipped[i] ^ 0x5a);
  for (const std::string& bytes : {good.substr(0, 20), good.substr(0, good.size() / 2), flipped,
                                   std::string("RIFF\4\0\0\0WEBPJUNK", 16) + std::string(20, 0)}) {
    const auto d = decode_texture_rgba8(bytes, 1 << 20, 1024);
    if (d.ok) continue;  // a flipped payload may still decode to (wrong) pixels: never a crash
    EXPECT_EQ(d.code, "texture_undecodable") << d.reason;
  }
  EXPECT_FALSE(decode_texture_rgba8(good.substr(0, 20), 1 << 20, 1024).ok);
}

// Material 0 samples texture 0 as its base colour: core source a red PNG, the extension's a
// green WebP (or `webp` as given).
GltfBuilder webp_asset(const std::string& webp, bool required) {
  GltfBuilder b;
  const int png = b.image_embedded(test::make_png(4, 4, 255, 0, 0, 255));
  const int image = b.image_embedded(webp, "image/webp");
  const int tex = b.texture(png);
  b.material("brushed").base_color_texture(tex);
  b.patch("/textures/0/extensions", Json{{"EXT_texture_webp", {{"source", image}}}});
  b.use_extension("EXT_texture_webp");
  if (required) {
    b.require_extension("EXT_texture_webp");
    b.mutate([](Json& d) { d["textures"][0].erase("source"); });
  }
  return b;
}

struct Resolved {
  TextureResolution res;
  std::vector<compute::SwatchJob> jobs;
};

Resolved resolve_upload(const GltfBuilder& b) {
  auto asset = api::load_gltf(b.upload_glb(), api::Limits{});
  if (!asset) throw std::runtime_error("fixture did not load: " + asset.error().detail);
  Resolved r;
  r.jobs.push_back({asset->materials.at(0), 1.5});
  auto res = resolve_textures(*asset, r.jobs, api::Limits{});
  if (!res) throw std::runtime_error(res.error().detail);
  r.res = std::move(*res);
  return r;
}

TEST(TextureWebp, ATextureSamplesTheExtensionsSource) {
  for (const bool required : {false, true}) {
    SCOPED_TRACE(required ? "required" : "used");
    const auto r = resolve_upload(webp_asset(make_webp(4, 4, 3, true, 0, 255, 0), required));
    EXPECT_TRUE(r.res.job_warnings[0].empty())
        << (r.res.job_warnings[0].empty() ? "" : r.res.job_warnings[0][0].detail);
    const int t = r.jobs[0].material.texture(api::TextureSlot::BaseColor).texture;
    ASSERT_GE(t, 0);
    const auto& tex = r.res.textures.at(std::size_t(t));
    EXPECT_EQ(tex.rgba[0], 0);  // green: the WebP, not the red PNG
    EXPECT_EQ(tex.rgba[1], 255);
    EXPECT_EQ(r.res.images_decoded, 1);
  }
}

TEST(TextureWebp, AnUndecodableWebpFallsBackToTheCoreSourceUnlessRequired) {
  std::string broken = make_webp(4, 4, 3, true, 0, 255, 0);
  broken.resize(24);  // its header survives, its pixels do not
  {
    const auto r = resolve_upload(webp_asset(broken, false));
    EXPECT_TRUE(r.res.job_warnings[0].empty())
        << (r.res.job_warnings[0].empty() ? "" : r.res.job_warnings[0][0].detail);
    const int t = r.jobs[0].material.texture(api::TextureSlot::BaseColor).texture;
    ASSERT_GE(t, 0);
    EXPECT_EQ(r.res.textures.at(std::size_t(t)).rgba[0], 255);  // the red PNG
    EXPECT_EQ(r.res.textures.at(std::size_t(t)).rgba[1], 0);
  }
  {
    const auto r = resolve_upload(webp_asset(broken, true));
    EXPECT_EQ(r.jobs[0].material.texture(api::TextureSlot::BaseColor).texture, -1);
    ASSERT_EQ(r.res.job_warnings[0].size(), 1u);
    const auto& w = r.res.job_warnings[0][0];
    EXPECT_EQ(w.code, "texture_undecodable");
    EXPECT_EQ(w.pointer, "/materials/0/pbrMetallicRoughness/baseColorTexture");
    EXPECT_NE(w.detail.find("/images/1"), std::string::npos) << w.detail;
  }
}

TEST(TextureWebp, BytesThatAreNoImageFallBackAtLoadTime) {
  // Not WebP at all (by magic): the image is unavailable when the upload is read, and the
  // texture samples its core source from the start.
  auto asset = api::load_gltf(webp_asset("not an image", false).upload_glb(), api::Limits{});
  ASSERT_TRUE(asset) << asset.error().detail;
  EXPECT_EQ(asset->textures.at(0).image, 0);
  EXPECT_EQ(asset->materials.at(0).texture(api::TextureSlot::BaseColor).texture, 0);
}

}  // namespace
}  // namespace swatchd::server
