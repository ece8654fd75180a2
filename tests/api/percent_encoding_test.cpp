// The one percent-decoder: strict %XX, '+' as space only when asked.
#include <gtest/gtest.h>

#include <string>

#include "api/percent_encoding.hpp"

namespace swatchd::api {
namespace {

TEST(PercentDecode, DecodesEscapesOfEitherCase) {
  EXPECT_EQ(percent_decode("a%20b"), "a b");
  EXPECT_EQ(percent_decode("%2e%2E%2f"), "../");
  EXPECT_EQ(percent_decode("%E2%82%AC"), "\xE2\x82\xAC");
  EXPECT_EQ(percent_decode("%ff%FF"), "\xFF\xFF");
}

TEST(PercentDecode, CopiesTextWithoutEscapes) {
  EXPECT_EQ(percent_decode(""), "");
  EXPECT_EQ(percent_decode("textures/base color.png"), "textures/base color.png");
}

TEST(PercentDecode, KeepsDecodedNulAndControlBytes) {
  EXPECT_EQ(percent_decode("a%00b"), std::string("a\0b", 3));
  EXPECT_EQ(percent_decode("a%0D%0Ab"), "a\r\nb");
}

TEST(PercentDecode, DoesNotDecodeTwice) {
  EXPECT_EQ(percent_decode("%252e"), "%2e");
}

TEST(PercentDecode, RejectsTruncatedOrNonHexEscapes) {
  for (const char* bad : {"%", "%4", "a%", "a%2", "%G0", "%0G", "%%41", "% 1", "%-1", "%+1"}) {
    EXPECT_FALSE(percent_decode(bad).has_value()) << bad;
    EXPECT_FALSE(percent_decode(bad, PlusMeans::Space).has_value()) << bad;
  }
}

TEST(PercentDecode, PlusIsItselfUnlessAQueryStringAsksForSpace) {
  EXPECT_EQ(percent_decode("a+b"), "a+b");
  EXPECT_EQ(percent_decode("a+b", PlusMeans::Space), "a b");
  EXPECT_EQ(percent_decode("%2B+", PlusMeans::Space), "+ ");  // an escaped '+' stays a '+'
}

}  // namespace
}  // namespace swatchd::api
