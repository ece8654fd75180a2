// encode_webp, encode_avif and encode_jpeg (server/image_io_*.cpp), each read back by a decoder
// other than its encoder's code path: libwebp's decoder, libheif's decoder, OIIO's libjpeg.
#include <gtest/gtest.h>
#include <libheif/heif.h>
#include <webp/decode.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "server/image_io.hpp"

namespace {

namespace sv = swatchd::server;

// Smooth gradients, dark values (where a gamma round trip in 8 bits loses steps), noise and
// straight alpha with fully transparent pixels whose colour is not black.
std::vector<std::uint8_t> test_image(int w, int h, bool opaque) {
  std::mt19937 rng(11);
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &px[(std::size_t(y) * w + x) * 4];
      p[0] = std::uint8_t(x * 255 / (w - 1));
      p[1] = std::uint8_t(y < h / 2 ? y % 12 : rng());  // 0..11: the darkest steps
      p[2] = std::uint8_t((x * y) & 0xff);
      p[3] = opaque ? 255 : x < 3 ? 0 : std::uint8_t(128 + y * 127 / (h - 1));
    }
  return px;
}

// What lossy encoders are for: smooth gradients (as a lit sphere is) with a little grain (as
// Monte Carlo noise or a texture adds), alpha as test_image's.
std::vector<std::uint8_t> smooth_image(int w, int h, bool opaque) {
  std::vector<std::uint8_t> px = test_image(w, h, opaque);
  std::mt19937 rng(5);
  const auto grain = [&](int v) {
    return std::uint8_t(std::clamp(v + int(rng() % 7) - 3, 0, 255));
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &px[(std::size_t(y) * w + x) * 4];
      p[0] = grain(x * 255 / (w - 1));
      p[1] = grain(y * 255 / (h - 1));
      p[2] = grain((x + y) * 255 / (w + h - 2));
    }
  return px;
}

// Mean absolute difference over the RGB of every pixel.
double mean_rgb_error(const std::vector<std::uint8_t>& a, const std::uint8_t* b, int channels_b,
                      std::size_t pixels) {
  double sum = 0;
  for (std::size_t i = 0; i < pixels; ++i)
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a[i * 4 + c]) - int(b[i * channels_b + c]));
  return sum / double(pixels * 3);
}

struct WebpDecoded {
  bool has_alpha = false;
  std::vector<std::uint8_t> rgba;
};
WebpDecoded decode_webp(const std::string& bytes, int w, int h) {
  WebpDecoded out;
  const auto* data = reinterpret_cast<const std::uint8_t*>(bytes.data());
  WebPBitstreamFeatures features;
  EXPECT_EQ(WebPGetFeatures(data, bytes.size(), &features), VP8_STATUS_OK);
  EXPECT_EQ(features.width, w);
  EXPECT_EQ(features.height, h);
  out.has_alpha = features.has_alpha;
  out.rgba.resize(std::size_t(w) * h * 4);
  EXPECT_NE(WebPDecodeRGBAInto(data, bytes.size(), out.rgba.data(), out.rgba.size(), w * 4),
            nullptr);
  return out;
}

TEST(EncodeWebp, LosslessKeepsEveryByteOfEveryPixelTransparentOnesIncluded) {
  const int w = 61, h = 40;
  const auto px = test_image(w, h, false);
  auto webp = sv::encode_webp(px.data(), w, h, true, 0);
  ASSERT_TRUE(webp.ok()) << webp.error().detail;
  EXPECT_EQ(webp->substr(0, 4), "RIFF");
  EXPECT_EQ(webp->substr(8, 4), "WEBP");
  const auto d = decode_webp(*webp, w, h);
  EXPECT_TRUE(d.has_alpha);
  std::size_t wrong = 0, first = px.size();
  for (std::size_t i = 0; i < px.size(); ++i)
    if (d.rgba[i] != px[i] && wrong++ == 0) first = i;
  EXPECT_EQ(wrong, 0u) << "first at byte " << first << ": " << int(d.rgba[first]) << " for "
                       << int(px[first]);
}

TEST(EncodeWebp, OpaqueImagesHaveNoAlphaAndKeepTheirColour) {
  const int w = 33, h = 17;
  const auto px = test_image(w, h, true);
  auto webp = sv::encode_webp(px.data(), w, h, false, 0);
  ASSERT_TRUE(webp.ok()) << webp.error().detail;
  const auto d = decode_webp(*webp, w, h);
  EXPECT_FALSE(d.has_alpha);
  EXPECT_EQ(d.rgba, px);
}

TEST(EncodeWebp, AQualityIsLossySmallerAndClose) {
  const int w = 128, h = 128;
  const auto px = smooth_image(w, h, true);
  auto lossless = sv::encode_webp(px.data(), w, h, false, 0);
  auto lossy = sv::encode_webp(px.data(), w, h, false, 60);
  ASSERT_TRUE(lossless.ok() && lossy.ok());
  EXPECT_LT(lossy->size(), lossless->size());
  const auto d = decode_webp(*lossy, w, h);
  const double err = mean_rgb_error(px, d.rgba.data(), 4, std::size_t(w) * h);
  EXPECT_GT(err, 0.0) << "quality 60 came back exact: not lossy";
  EXPECT_LT(err, 12.0);
}

TEST(EncodeWebp, RefusesAQualityOutsideZeroToHundred) {
  const auto px = test_image(4, 4, true);
  EXPECT_FALSE(sv::encode_webp(px.data(), 4, 4, false, 101).ok());
  EXPECT_FALSE(sv::encode_webp(px.data(), 4, 4, false, -1).ok());
}

// libheif's decoder; RGB or RGBA as the file holds.
struct HeifDecoded {
  int width = 0, height = 0;
  bool has_alpha = false;
  std::vector<std::uint8_t> pixels;  // interleaved, 3 or 4 channels
};
HeifDecoded decode_avif(const std::string& bytes) {
  HeifDecoded out;
  heif_context* ctx = heif_context_alloc();
  heif_error e =
      heif_context_read_from_memory_without_copy(ctx, bytes.data(), bytes.size(), nullptr);
  EXPECT_EQ(e.code, heif_error_Ok) << e.message;
  heif_image_handle* handle = nullptr;
  if (e.code == heif_error_Ok) e = heif_context_get_primary_image_handle(ctx, &handle);
  if (handle) {
    out.has_alpha = heif_image_handle_has_alpha_channel(handle);
    heif_image* img = nullptr;
    e = heif_decode_image(
        handle, &img, heif_colorspace_RGB,
        out.has_alpha ? heif_chroma_interleaved_RGBA : heif_chroma_interleaved_RGB, nullptr);
    EXPECT_EQ(e.code, heif_error_Ok) << e.message;
    if (img) {
      out.width = heif_image_get_width(img, heif_channel_interleaved);
      out.height = heif_image_get_height(img, heif_channel_interleaved);
      int stride = 0;
      const std::uint8_t* p = heif_image_get_plane_readonly(img, heif_channel_interleaved, &stride);
      const int row = out.width * (out.has_alpha ? 4 : 3);
      for (int y = 0; y < out.height; ++y)
        out.pixels.insert(out.pixels.end(), p + std::size_t(y) * stride,
                          p + std::size_t(y) * stride + row);
      heif_image_release(img);
    }
    heif_image_handle_release(handle);
  }
  heif_context_free(ctx);
  return out;
}

TEST(EncodeAvif, DecodesToTheImageWithAlphaOnlyWhenAsked) {
  const int w = 64, h = 48;
  const auto px = smooth_image(w, h, false);
  for (bool alpha : {false, true}) {
    auto avif = sv::encode_avif(px.data(), w, h, alpha, 90);
    ASSERT_TRUE(avif.ok()) << avif.error().detail;
    EXPECT_EQ(avif->substr(4, 8), "ftypavif");
    const auto d = decode_avif(*avif);
    ASSERT_EQ(d.width, w);
    ASSERT_EQ(d.height, h);
    EXPECT_EQ(d.has_alpha, alpha);
    const int channels = alpha ? 4 : 3;
    ASSERT_EQ(d.pixels.size(), std::size_t(w) * h * channels);
    // Only where alpha is 255: the encoder may change the colour under transparent pixels.
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
      if (px[i * 4 + 3] != 255 && alpha) continue;
      for (int c = 0; c < 3; ++c)
        sum += std::abs(int(px[i * 4 + c]) - int(d.pixels[i * channels + c]));
      n += 3;
    }
    EXPECT_LT(sum / double(n), 6.0) << "alpha " << alpha;
    if (alpha) {
      int alpha_error = 0;
      for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
        alpha_error =
            std::max(alpha_error, std::abs(int(px[i * 4 + 3]) - int(d.pixels[i * 4 + 3])));
      EXPECT_LE(alpha_error, 16);
    }
  }
}

TEST(EncodeJpeg, IsAnOpaqueJpegCloseToTheImage) {
  const int w = 64, h = 64;
  const auto px = smooth_image(w, h, true);
  auto jpeg = sv::encode_jpeg(px.data(), w, h, 90);
  ASSERT_TRUE(jpeg.ok()) << jpeg.error().detail;
  EXPECT_EQ(jpeg->substr(0, 3), "\xff\xd8\xff");
  auto d = sv::decode_image(*jpeg);
  ASSERT_TRUE(d.ok()) << d.error().detail;
  ASSERT_EQ(d->width, w);
  ASSERT_EQ(d->channels, 3);
  std::vector<std::uint8_t> bytes(d->pixels.size());
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = std::uint8_t(d->pixels[i] * 255 + 0.5f);
  EXPECT_LT(mean_rgb_error(px, bytes.data(), 3, std::size_t(w) * h), 6.0);
}

}  // namespace
