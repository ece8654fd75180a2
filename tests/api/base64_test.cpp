#include <gtest/gtest.h>

#include <vector>

#include "api/base64.hpp"

namespace swatchd::api {

TEST(Base64, RoundTripsEveryLengthModuloThree) {
  for (const std::string& s : std::vector<std::string>{"", "f", "fo", "foo", "foob", "fooba",
                                                       "foobar", std::string("\0\xff\x10", 3)}) {
    const std::string e = base64_encode(s);
    EXPECT_EQ(e.size() % 4, 0u);
    auto d = base64_decode(e);
    ASSERT_TRUE(d.has_value()) << e;
    EXPECT_EQ(*d, s);
  }
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
}

TEST(Base64, DecodingIsStrict) {
  EXPECT_FALSE(base64_decode("Zm9v!").has_value());
  EXPECT_FALSE(base64_decode("Zm=9v").has_value());
  EXPECT_FALSE(base64_decode("Z").has_value());
}

}  // namespace swatchd::api
