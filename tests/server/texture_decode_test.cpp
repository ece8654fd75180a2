// server/texture_decode: only the requested materials' images are decoded, once each; failures
// (missing, corrupt, oversize, over budget) clear the slot with a warning; grey, grey+alpha,
// 16-bit and JPEG images expand to 8-bit RGBA; downscaling averages colour in linear light.
#include <gtest/gtest.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <chrono>
#include <cstring>

#include "api/gltf_upload.hpp"
#include "server/texture_decode.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace swatchd::server {
namespace {

using api::TextureSlot;
using test::GltfBuilder;
using test::make_png;

// Any image through OIIO's writer (grey, grey+alpha, 16-bit PNG; JPEG).
std::string encode_oiio(const char* name, int w, int h, int channels, OIIO::TypeDesc type,
                        const void* data) {
  std::vector<unsigned char> bytes;
  OIIO::Filesystem::IOVecOutput proxy(bytes);
  OIIO::ImageSpec spec(w, h, channels, type);
  if (channels == 2 || channels == 4) spec.alpha_channel = channels - 1;
  spec.attribute("oiio:UnassociatedAlpha", 1);
  auto out = OIIO::ImageOutput::create(name, &proxy);
  if (!out || !out->open(name, spec) || !out->write_image(type, data) || !out->close())
    throw std::runtime_error("encoding a test image failed");
  return std::string(bytes.begin(), bytes.end());
}

api::Asset load(const GltfBuilder& b) {
  auto a = api::load_gltf(b.upload_glb(), api::Limits{});
  if (!a) throw std::runtime_error("fixture did not load: " + a.error().detail);
  return std::move(*a);
}

std::vector<compute::SwatchJob> jobs_for(const api::Asset& a,
                                         std::initializer_list<int> materials) {
  std::vector<compute::SwatchJob> jobs;
  for (int m : materials) jobs.push_back({a.materials.at(std::size_t(m)), 1.5});
  return jobs;
}

TextureResolution resolve(const api::Asset& a, std::vector<compute::SwatchJob>& jobs,
                          const api::Limits& limits = {}, const TextureDecodeOptions& o = {}) {
  auto r = resolve_textures(a, jobs, limits, o);
  if (!r) throw std::runtime_error(r.error().detail);
  return std::move(*r);
}

// A hand-made asset: material 0 samples texture 0 (image 0 with these bytes) in `slot`.
api::Asset asset_with_image(std::string bytes, TextureSlot slot = TextureSlot::BaseColor,
                            bool available = true) {
  api::Asset a;
  a.images.push_back({"image/png", std::move(bytes), available, "/images/0"});
  a.textures.push_back({0, -1});
  api::Material m;
  m.index = 0;
  m.name = "m";
  m.texture(slot).texture = 0;
  a.materials.push_back(m);
  return a;
}

TEST(TextureDecode, DecodesOnlyTheRequestedMaterialsImages) {
  GltfBuilder b;
  const int red = b.texture(b.image_embedded(make_png(4, 2, 255, 0, 0)));
  const int blue = b.texture(b.image_embedded(make_png(2, 2, 0, 0, 255)));
  b.material("red").base_color_texture(red);
  b.material("blue").base_color_texture(blue);
  const api::Asset a = load(b);
  auto jobs = jobs_for(a, {1, 1});  // "blue" at two IORs
  const auto r = resolve(a, jobs);
  EXPECT_EQ(r.images_decoded, 1);
  EXPECT_EQ(r.decoded_pixels, 4u);
  EXPECT_EQ(r.decoded_bytes, 16u);
  ASSERT_EQ(r.textures.size(), 1u);  // stored once for both jobs
  const auto& t = r.textures[0];
  EXPECT_EQ(t.width, 2);
  EXPECT_EQ(t.height, 2);
  EXPECT_TRUE(t.srgb);
  EXPECT_EQ(t.rgba[0], 0);
  EXPECT_EQ(t.rgba[2], 255);
  EXPECT_EQ(t.rgba[3], 255);
  for (const auto& j : jobs) EXPECT_EQ(j.material.texture(TextureSlot::BaseColor).texture, 0);
  ASSERT_EQ(r.job_warnings.size(), 2u);
  EXPECT_TRUE(r.job_warnings[0].empty());
  EXPECT_GE(r.decode_ms, 0.0);
}

TEST(TextureDecode, OneDecodePerImageOneTexturePerColourSpaceAndSampler) {
  GltfBuilder b;
  const int img = b.image_embedded(make_png(2, 2, 10, 20, 30, 40));
  const int nearest = b.sampler({{"magFilter", 9728}, {"minFilter", 9728}, {"wrapS", 33071}});
  const int t_default = b.texture(img);
  const int t_nearest = b.texture(img, nearest);
  b.material("a")
      .base_color_texture(t_default)
      .metallic_roughness_texture(t_default)
      .emissive_texture(t_default)
      .occlusion_texture(t_nearest, 0.5);
  const api::Asset a = load(b);
  auto jobs = jobs_for(a, {0});
  const auto r = resolve(a, jobs);
  EXPECT_EQ(r.images_decoded, 1);
  ASSERT_EQ(r.textures.size(), 3u);  // (default, sRGB), (default, linear), (nearest, linear)
  const auto& m = jobs[0].material;
  const int base = m.texture(TextureSlot::BaseColor).texture;
  const int mr = m.texture(TextureSlot::MetallicRoughness).texture;
  const int em = m.texture(TextureSlot::Emissive).texture;
  const int occ = m.texture(TextureSlot::Occlusion).texture;
  EXPECT_EQ(base, em);
  EXPECT_NE(base, mr);
  EXPECT_NE(mr, occ);
  EXPECT_TRUE(r.textures[std::size_t(base)].srgb);
  EXPECT_FALSE(r.textures[std::size_t(mr)].srgb);
  const auto& tn = r.textures[std::size_t(occ)];
  EXPECT_EQ(tn.mag_filter, 9728);
  EXPECT_EQ(tn.min_filter, 9728);
  EXPECT_EQ(tn.wrap_s, 33071);
  EXPECT_EQ(tn.wrap_t, 10497);
  // The default sampler: LINEAR / LINEAR_MIPMAP_LINEAR / REPEAT.
  const auto& td = r.textures[std::size_t(base)];
  EXPECT_EQ(td.mag_filter, 9729);
  EXPECT_EQ(td.min_filter, 9987);
  EXPECT_EQ(td.wrap_s, 10497);
  EXPECT_EQ(td.rgba, (std::vector<std::uint8_t>{10, 20, 30, 40, 10, 20, 30, 40, 10, 20, 30, 40, 10,
                                                20, 30, 40}));
  EXPECT_EQ(m.texture(TextureSlot::Occlusion).scale, 0.5f);  // untouched
}

TEST(TextureDecode, UnavailableOrDanglingReferencesClearTheSlotWithAWarning) {
  api::Asset a = asset_with_image(make_png(2, 2), TextureSlot::Normal, /*available=*/false);
  a.textures.push_back({-1, -1});  // texture 1: no source
  a.materials[0].texture(TextureSlot::Emissive).texture = 1;
  a.materials[0].texture(TextureSlot::Occlusion).texture = 7;  // no texture 7
  auto jobs = jobs_for(a, {0});
  const auto r = resolve(a, jobs);
  EXPECT_EQ(r.images_decoded, 0);
  EXPECT_TRUE(r.textures.empty());
  const auto& m = jobs[0].material;
  for (TextureSlot s : {TextureSlot::Normal, TextureSlot::Emissive, TextureSlot::Occlusion})
    EXPECT_EQ(m.texture(s).texture, -1);
  ASSERT_EQ(r.job_warnings[0].size(), 3u);
  for (const auto& w : r.job_warnings[0]) EXPECT_EQ(w.code, "texture_missing");
  const auto& w = r.job_warnings[0][0];  // slot order: Normal first
  EXPECT_EQ(w.pointer, "/materials/0/normalTexture");
  EXPECT_NE(w.detail.find("normalTexture"), std::string::npos) << w.detail;
  EXPECT_NE(w.detail.find("/images/0"), std::string::npos) << w.detail;
  EXPECT_EQ(m.warnings.size(), 3u);  // also on the job's material
}

TEST(TextureDecode, CorruptBytesAreAWarningNeverACrash) {
  std::string bad_crc = make_png(4, 4, 1, 2, 3, 4);
  bad_crc[bad_crc.size() - 30] ^= 0x5A;  // inside IDAT: its CRC no longer matches
  std::string truncated = make_png(16, 16).substr(0, 60);
  std::string not_an_image = "\x89PNG\r\n\x1a\n but then nothing like an IHDR";
  std::string fake_jpeg = test::fake_jpeg();
  for (const std::string& bytes :
       {bad_crc, truncated, not_an_image, fake_jpeg, std::string("GIF89a")}) {
    api::Asset a = asset_with_image(bytes, TextureSlot::SheenColor);
    auto jobs = jobs_for(a, {0});
    const auto r = resolve(a, jobs);
    EXPECT_EQ(r.images_decoded, 0);
    EXPECT_TRUE(r.textures.empty());
    EXPECT_EQ(jobs[0].material.texture(TextureSlot::SheenColor).texture, -1);
    ASSERT_EQ(r.job_warnings[0].size(), 1u);
    EXPECT_EQ(r.job_warnings[0][0].code, "texture_undecodable");
    EXPECT_EQ(r.job_warnings[0][0].pointer,
              "/materials/0/extensions/KHR_materials_sheen/sheenColorTexture");
    EXPECT_NE(r.job_warnings[0][0].detail.find("sheenColorTexture"), std::string::npos);
  }
}

TEST(TextureDecode, AnOversizeHeaderIsRefusedBeforeDecoding) {
  const auto t0 = std::chrono::steady_clock::now();
  api::Asset a = asset_with_image(test::make_png_claiming(16384, 16384));
  auto jobs = jobs_for(a, {0});
  const auto r = resolve(a, jobs);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.images_decoded, 0);
  EXPECT_EQ(r.decoded_pixels, 0u);
  EXPECT_EQ(jobs[0].material.texture(TextureSlot::BaseColor).texture, -1);
  ASSERT_EQ(r.job_warnings[0].size(), 1u);
  EXPECT_EQ(r.job_warnings[0][0].code, "texture_too_large");
  EXPECT_NE(r.job_warnings[0][0].detail.find("16384x16384"), std::string::npos);
  EXPECT_LT(ms, 500.0);  // 2^28 pixels were never touched

  // The limit is exact: Limits::max_image_pixels pixels pass, one more row does not.
  api::Limits small;
  small.max_image_pixels = 16;
  api::Asset ok = asset_with_image(make_png(4, 4)), over = asset_with_image(make_png(4, 5));
  auto j1 = jobs_for(ok, {0}), j2 = jobs_for(over, {0});
  EXPECT_EQ(resolve(ok, j1, small).images_decoded, 1);
  const auto r2 = resolve(over, j2, small);
  EXPECT_EQ(r2.images_decoded, 0);
  EXPECT_EQ(r2.job_warnings[0].at(0).code, "texture_too_large");
}

TEST(TextureDecode, AJpegHeaderIsCheckedBeforeItsPixelsToo) {
  std::vector<std::uint8_t> px(8 * 8 * 3, 128);
  std::string jpeg = encode_oiio("t.jpg", 8, 8, 3, OIIO::TypeDesc::UINT8, px.data());
  std::size_t sof = 2;  // walk the marker segments to the frame header (SOF0..SOF2)
  while (sof + 4 < jpeg.size() && std::uint8_t(jpeg[sof]) == 0xFF &&
         !(std::uint8_t(jpeg[sof + 1]) >= 0xC0 && std::uint8_t(jpeg[sof + 1]) <= 0xC2))
    sof += 2 + (std::size_t(std::uint8_t(jpeg[sof + 2])) << 8 | std::uint8_t(jpeg[sof + 3]));
  ASSERT_LT(sof + 9, jpeg.size());
  ASSERT_EQ(std::uint8_t(jpeg[sof]), 0xFF);
  jpeg[sof + 5] = char(0xEA), jpeg[sof + 6] = char(0x60);  // height 60000
  jpeg[sof + 7] = char(0xEA), jpeg[sof + 8] = char(0x60);  // width 60000
  const auto d = decode_texture_rgba8(jpeg, 4096u * 4096u, 16384);
  EXPECT_FALSE(d.ok);
  EXPECT_EQ(d.code, "texture_too_large");
  EXPECT_EQ(d.declared_width, 60000);
}

TEST(TextureDecode, TheRequestPixelBudgetStopsFurtherDecodes) {
  GltfBuilder b;
  const int t0 = b.texture(b.image_embedded(make_png(4, 4, 255, 0, 0)));
  const int t1 = b.texture(b.image_embedded(make_png(4, 4, 0, 255, 0)));
  b.material("a").base_color_texture(t0).emissive_texture(t1);
  const api::Asset a = load(b);
  api::Limits limits;
  limits.max_total_pixels = 20;  // the first 16 fit, the next 16 do not
  auto jobs = jobs_for(a, {0});
  const auto r = resolve(a, jobs, limits);
  EXPECT_EQ(r.images_decoded, 1);
  EXPECT_EQ(jobs[0].material.texture(TextureSlot::BaseColor).texture, 0);
  EXPECT_EQ(jobs[0].material.texture(TextureSlot::Emissive).texture, -1);
  ASSERT_EQ(r.job_warnings[0].size(), 1u);
  EXPECT_EQ(r.job_warnings[0][0].code, "texture_budget_exceeded");
}

TEST(TextureDecode, GreyGreyAlphaAnd16BitExpandToRgba8) {
  {
    const std::uint8_t g[4] = {0, 77, 200, 255};
    const auto d = decode_texture_rgba8(encode_oiio("g.png", 2, 2, 1, OIIO::TypeDesc::UINT8, g),
                                        1 << 20, 1024);
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_EQ(d.rgba, (std::vector<std::uint8_t>{0, 0, 0, 255, 77, 77, 77, 255, 200, 200, 200, 255,
                                                 255, 255, 255, 255}));
  }
  {
    const std::uint8_t ga[4] = {90, 0, 180, 33};  // alpha 0 must not zero the grey (straight)
    const auto d = decode_texture_rgba8(encode_oiio("ga.png", 2, 1, 2, OIIO::TypeDesc::UINT8, ga),
                                        1 << 20, 1024);
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_EQ(d.rgba, (std::vector<std::uint8_t>{90, 90, 90, 0, 180, 180, 180, 33}));
  }
  {
    const std::uint16_t rgb16[6] = {0, 65535, 0x8080, 0x1234, 0xFFFF, 0};
    const auto d = decode_texture_rgba8(
        encode_oiio("c16.png", 2, 1, 3, OIIO::TypeDesc::UINT16, rgb16), 1 << 20, 1024);
    ASSERT_TRUE(d.ok) << d.reason;
    ASSERT_EQ(d.rgba.size(), 8u);
    EXPECT_EQ(d.rgba[0], 0);
    EXPECT_EQ(d.rgba[1], 255);
    EXPECT_EQ(d.rgba[2], 128);  // 0x8080 = 128.0 * 257
    EXPECT_EQ(d.rgba[3], 255);  // no alpha: opaque
    EXPECT_NEAR(d.rgba[4], 0x1234 * 255.0 / 65535.0, 1.0);
    EXPECT_EQ(d.rgba[5], 255);
    EXPECT_EQ(d.rgba[6], 0);
    EXPECT_EQ(d.rgba[7], 255);
  }
  {
    const std::uint16_t ga16[2] = {0x4040, 0x8080};
    const auto d = decode_texture_rgba8(
        encode_oiio("ga16.png", 1, 1, 2, OIIO::TypeDesc::UINT16, ga16), 1 << 20, 1024);
    ASSERT_TRUE(d.ok) << d.reason;
    EXPECT_EQ(d.rgba, (std::vector<std::uint8_t>{64, 64, 64, 128}));
  }
}

TEST(TextureDecode, JpegDecodes) {
  std::vector<std::uint8_t> px(16 * 16 * 3);
  for (std::size_t i = 0; i < px.size(); i += 3) px[i] = 200, px[i + 1] = 100, px[i + 2] = 50;
  const auto d = decode_texture_rgba8(
      encode_oiio("t.jpg", 16, 16, 3, OIIO::TypeDesc::UINT8, px.data()), 1 << 20, 1024);
  ASSERT_TRUE(d.ok) << d.reason;
  EXPECT_EQ(d.width, 16);
  EXPECT_NEAR(d.rgba[0], 200, 4);
  EXPECT_NEAR(d.rgba[1], 100, 4);
  EXPECT_NEAR(d.rgba[2], 50, 4);
  EXPECT_EQ(d.rgba[3], 255);
}

// Alternating black and white columns, w x h.
std::string stripes_png(int w, int h) {
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c) px[(std::size_t(y) * w + x) * 4 + c] = c == 3 || x % 2 ? 255 : 0;
  return encode_oiio("s.png", w, h, 4, OIIO::TypeDesc::UINT8, px.data());
}

TEST(TextureDecode, DownscalesToTheSideLimitInLinearLightForColour) {
  GltfBuilder b;
  const int t = b.texture(b.image_embedded(stripes_png(2048, 8)));
  b.material("a").base_color_texture(t).metallic_roughness_texture(t);
  const api::Asset a = load(b);
  auto jobs = jobs_for(a, {0});
  const auto r = resolve(a, jobs);
  ASSERT_EQ(r.textures.size(), 2u);
  EXPECT_EQ(r.side_limit, 1024);
  EXPECT_EQ(r.decoded_bytes, 2048u * 8u * 4u);
  for (const auto& tex : r.textures) {
    EXPECT_EQ(tex.width, 1024);
    EXPECT_EQ(tex.height, 4);                 // aspect kept: 2048x8 -> 1024x4
    const int expect = tex.srgb ? 188 : 128;  // mean of 0 and 1 in linear light, or of the codes
    EXPECT_EQ(tex.rgba[0], expect);
    EXPECT_EQ(tex.rgba[4 * 500 + 1], expect);
    EXPECT_EQ(tex.rgba[3], 255);
  }
  EXPECT_EQ(r.texture_bytes, 2u * 1024u * 4u * 4u);
  EXPECT_TRUE(r.job_warnings[0].empty());  // the normal size limit is no warning
}

TEST(TextureDecode, TheBatchTexelBudgetHalvesTheSideWithAWarning) {
  GltfBuilder b;
  const int t = b.texture(b.image_embedded(make_png(64, 64, 9, 9, 9)));
  b.material("a").base_color_texture(t);
  const api::Asset a = load(b);
  auto jobs = jobs_for(a, {0});
  TextureDecodeOptions o;
  o.max_texel_bytes = 32 * 32 * 4 * 2;  // 64x64 with mips does not fit, 32x32 does
  const auto r = resolve(a, jobs, {}, o);
  ASSERT_EQ(r.textures.size(), 1u);
  EXPECT_EQ(r.side_limit, 32);
  EXPECT_EQ(r.textures[0].width, 32);
  EXPECT_EQ(r.textures[0].rgba[0], 9);
  EXPECT_EQ(jobs[0].material.texture(TextureSlot::BaseColor).texture, 0);
  ASSERT_EQ(r.job_warnings[0].size(), 1u);
  EXPECT_EQ(r.job_warnings[0][0].code, "texture_downscaled");
}

TEST(TextureDecode, FitWithinKeepsTheAspectRatio) {
  int w, h;
  fit_within(4096, 1024, 1024, w, h);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 256);
  fit_within(3000, 1, 1024, w, h);
  EXPECT_EQ(w, 1024);
  EXPECT_EQ(h, 1);
  fit_within(500, 700, 1024, w, h);
  EXPECT_EQ(w, 500);
  EXPECT_EQ(h, 700);
}

}  // namespace
}  // namespace swatchd::server
