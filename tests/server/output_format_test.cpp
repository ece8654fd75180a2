// format=auto (server/output_format.cpp): Accept with q-values, specific types over wildcards,
// jpeg never for a transparent background, png when nothing else fits.
#include <gtest/gtest.h>

#include "server/output_format.hpp"

namespace {

using swatchd::api::Format;
using swatchd::server::negotiate_format;
using swatchd::server::resolve_auto_format;

TEST(NegotiateFormat, NoHeaderOrOnlyWildcardsGivePng) {
  EXPECT_EQ(negotiate_format("", false), Format::Png);
  EXPECT_EQ(negotiate_format("*/*", false), Format::Png);
  EXPECT_EQ(negotiate_format("image/*", false), Format::Png);
  EXPECT_EQ(negotiate_format("text/html, application/json", false), Format::Png);
}

TEST(NegotiateFormat, ABrowsersImageAcceptGetsWebp) {
  // What Chromium and Firefox send for <img>: avif and webp named, png only through image/*.
  EXPECT_EQ(
      negotiate_format("image/avif,image/webp,image/apng,image/svg+xml,image/*,*/*;q=0.8", false),
      Format::Webp);
  EXPECT_EQ(negotiate_format("image/avif,image/webp,*/*", false), Format::Webp);
}

TEST(NegotiateFormat, TheHighestQWins) {
  EXPECT_EQ(negotiate_format("image/webp;q=0.5, image/avif;q=0.9", false), Format::Avif);
  EXPECT_EQ(negotiate_format("image/png;q=0.1, image/jpeg", false), Format::Jpeg);
  EXPECT_EQ(negotiate_format("image/webp; q=1.0, image/png;q=0.999", false), Format::Webp);
  EXPECT_EQ(negotiate_format("IMAGE/WEBP", false), Format::Webp);
}

TEST(NegotiateFormat, QZeroExcludesEvenUnderAWildcard) {
  EXPECT_EQ(negotiate_format("image/png;q=0, image/*", false), Format::Webp);
  EXPECT_EQ(negotiate_format("image/png;q=0, image/webp;q=0, image/*;q=0.5", false), Format::Avif);
}

TEST(NegotiateFormat, AMalformedQIgnoresItsRange) {
  EXPECT_EQ(negotiate_format("image/jpeg;q=2, image/webp;q=0.5", false), Format::Webp);
  EXPECT_EQ(negotiate_format("image/jpeg;q=abc", false), Format::Png);
}

TEST(NegotiateFormat, JpegIsNeverChosenForATransparentBackground) {
  EXPECT_EQ(negotiate_format("image/jpeg", false), Format::Jpeg);
  EXPECT_EQ(negotiate_format("image/jpeg", true), Format::Png);
  EXPECT_EQ(negotiate_format("image/jpeg, image/avif;q=0.5", true), Format::Avif);
}

TEST(ResolveAutoFormat, ReplacesAutoAndReportsIt) {
  swatchd::api::Params p = {{"size", "64"}, {"format", "auto"}};
  EXPECT_TRUE(resolve_auto_format(p, "image/webp"));
  EXPECT_EQ(p[1].second, "webp");
  swatchd::api::Params fixed = {{"format", "png"}};
  EXPECT_FALSE(resolve_auto_format(fixed, "image/webp"));
  EXPECT_EQ(fixed[0].second, "png");
  swatchd::api::Params transparent = {{"background", "transparent"}, {"format", "auto"}};
  EXPECT_TRUE(resolve_auto_format(transparent, "image/jpeg"));
  EXPECT_EQ(transparent[1].second, "png");
}

}  // namespace
