// api/srgb.hpp: the one sRGB transfer function of the C++ side.
#include "api/srgb.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace swatchd::api {
namespace {

TEST(Srgb, EndpointsMapToThemselves) {
  EXPECT_EQ(srgb_decode(0.0f), 0.0f);
  EXPECT_EQ(srgb_encode(0.0f), 0.0f);
  EXPECT_NEAR(srgb_decode(1.0), 1.0, 1e-12);
  EXPECT_NEAR(srgb_encode(1.0), 1.0, 1e-12);
}

TEST(Srgb, MidGreyDecodesToTheStandardsValue) {
  // IEC 61966-2-1: code 128 (0.50196) is 21.6% linear; 0.5 encoded is 21.404%.
  EXPECT_NEAR(srgb_decode(0.5), 0.214041, 1e-6);
  EXPECT_NEAR(srgb_decode(0.5f), 0.214041f, 1e-6f);
}

TEST(Srgb, BothSegmentsMeetAtTheKnee) {
  // The linear segment ends at 0.04045 encoded, 0.0031308 linear. Across the knee each step
  // moves the value by no more than the steeper side's slope allows (decode 1/12.92 at most
  // there, encode 12.92 at most), plus 1e-7 for the standard's rounded constants.
  const double h = 1e-7;
  EXPECT_NEAR(srgb_decode(0.04045), 0.04045 / 12.92, 1e-12);
  EXPECT_LE(std::abs(srgb_decode(0.04045 + h) - srgb_decode(0.04045)), h / 12.92 * 1.01 + 1e-7);
  EXPECT_LE(std::abs(srgb_encode(0.0031308 + h) - srgb_encode(0.0031308)), 12.92 * h + 1e-7);
}

TEST(Srgb, EncodeInvertsDecodeOverTheRange) {
  for (int i = 0; i <= 1000; ++i) {
    const double c = i / 1000.0;
    EXPECT_NEAR(srgb_encode(srgb_decode(c)), c, 1e-9) << c;
    EXPECT_NEAR(srgb_encode(srgb_decode(float(c))), float(c), 2e-6f) << c;
  }
}

TEST(Srgb, DecodeIsMonotonic) {
  float prev = -1;
  for (int i = 0; i <= 255; ++i) {
    const float v = srgb_decode(i / 255.0f);
    EXPECT_GT(v, prev) << i;
    prev = v;
  }
}

}  // namespace
}  // namespace swatchd::api
