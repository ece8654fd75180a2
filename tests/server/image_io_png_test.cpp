// encode_png (libdeflate, server/image_io_png.cpp): lossless at every level and row filter, read
// back by an independent decoder (OIIO's libpng), with the sRGB chunk and straight alpha.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "server/image_io.hpp"

namespace {

using swatchd::server::decode_image;
using swatchd::server::encode_png;
using swatchd::server::PngFilter;
using swatchd::server::PngSettings;

// Noise with smooth regions and transparent pixels: every filter predicts some of it well.
std::vector<std::uint8_t> test_image(int w, int h) {
  std::mt19937 rng(7);
  std::vector<std::uint8_t> px(std::size_t(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      std::uint8_t* p = &px[(std::size_t(y) * w + x) * 4];
      const bool noisy = (x / 8 + y / 8) % 2 == 0;
      p[0] = noisy ? std::uint8_t(rng()) : std::uint8_t(x * 3);
      p[1] = noisy ? std::uint8_t(rng()) : std::uint8_t(y * 5);
      p[2] = std::uint8_t(x ^ y);
      p[3] = x < 4 ? 0 : std::uint8_t(255 - y);  // straight alpha, some fully transparent
    }
  return px;
}

void expect_round_trip(const PngSettings& settings, int w, int h) {
  const auto px = test_image(w, h);
  auto png = encode_png(px.data(), w, h, settings);
  ASSERT_TRUE(png.ok()) << png.error().detail;
  auto decoded = decode_image(*png);
  ASSERT_TRUE(decoded.ok());
  ASSERT_EQ(decoded->width, w);
  ASSERT_EQ(decoded->height, h);
  ASSERT_EQ(decoded->channels, 4);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < px.size(); ++i)
    if (std::uint8_t(decoded->pixels[i] * 255.0f + 0.5f) != px[i]) ++wrong;
  EXPECT_EQ(wrong, 0u) << "level " << settings.level << " filter " << int(settings.filter);
}

TEST(EncodePng, EveryFilterAndLevelIsLossless) {
  for (PngFilter f : {PngFilter::None, PngFilter::Sub, PngFilter::Up, PngFilter::Paeth})
    for (int level : {0, 1, 6, 12}) expect_round_trip({level, f}, 37, 29);
}

TEST(EncodePng, OnePixelAndWideImagesRoundTrip) {
  expect_round_trip({}, 1, 1);
  expect_round_trip({}, 300, 2);
}

TEST(EncodePng, DeclaresSrgbRightAfterTheHeader) {
  const auto px = test_image(8, 8);
  auto png = encode_png(px.data(), 8, 8);
  ASSERT_TRUE(png.ok());
  ASSERT_GT(png->size(), 45u);
  EXPECT_EQ(png->substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png->substr(37, 4), "sRGB");  // 8 signature + 25 IHDR, then length, type
}

TEST(EncodePng, HigherLevelsAreNoLarger) {
  const auto px = test_image(128, 128);
  auto fast = encode_png(px.data(), 128, 128, {1, PngFilter::Sub});
  auto small = encode_png(px.data(), 128, 128, {12, PngFilter::Sub});
  auto stored = encode_png(px.data(), 128, 128, {0, PngFilter::Sub});
  ASSERT_TRUE(fast.ok() && small.ok() && stored.ok());
  EXPECT_LE(small->size(), fast->size());
  EXPECT_LT(fast->size(), stored->size());
}

TEST(EncodePng, RefusesALevelOutsideLibdeflates) {
  const auto px = test_image(4, 4);
  EXPECT_FALSE(encode_png(px.data(), 4, 4, {13, PngFilter::Sub}).ok());
  EXPECT_FALSE(encode_png(px.data(), 4, 4, {-1, PngFilter::Sub}).ok());
}

}  // namespace
