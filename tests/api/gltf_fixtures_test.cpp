// The generated fixtures themselves (tests/support/gltf_fixtures.hpp).
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

TEST(GltfFixtures, PngHasSignatureIhdrAndValidCrc) {
  const std::string png = test::make_png(2, 2);
  ASSERT_GE(png.size(), 33u);
  EXPECT_EQ(png.substr(0, 8), "\x89PNG\r\n\x1a\n");
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  // CRC of the IHDR chunk covers type + 13 data bytes.
  const std::uint32_t crc = test::crc32(png.substr(12, 17));
  const auto b = [&](int i) { return std::uint32_t(std::uint8_t(png[29 + i])); };
  EXPECT_EQ(crc, (b(0) << 24) | (b(1) << 16) | (b(2) << 8) | b(3));
  EXPECT_EQ(test::crc32("123456789"), 0xCBF43926u);
  EXPECT_EQ(test::base64_encode("foob"), "Zm9vYg==");
}

TEST(GltfFixtures, GlbIsPaddedAndHasExactLength) {
  GltfBuilder b;
  b.material("x").base_color_texture(b.texture(b.image_embedded("abc")));
  const std::string glb = b.glb();
  EXPECT_EQ(glb.size() % 4, 0u);
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_EQ(test::le32(static_cast<std::uint32_t>(glb.size())), glb.substr(8, 4));
}

}  // namespace
