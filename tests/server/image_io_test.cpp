// decode_environment on broken files: the client's bad bytes are a 422 naming the environment,
// never an internal error, and a hostile header is refused before OpenEXR allocates for it (both
// found by the environment fuzz target, docs/fuzzing.md).
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "server/image_io.hpp"

namespace {

using swatchd::api::ErrorCode;
using swatchd::server::decode_environment;

std::string tiny_exr() {
  std::vector<float> rgba(8 * 4 * 4, 0.5f);
  auto exr = swatchd::server::encode_exr(rgba.data(), 8, 4);
  EXPECT_TRUE(exr.ok());
  return exr ? *exr : std::string();
}

TEST(DecodeEnvironment, ValidExrDecodes) {
  auto env = decode_environment(tiny_exr(), {}, "k");
  ASSERT_TRUE(env.ok()) << env.error().detail;
  EXPECT_EQ((*env)->width, 8);
  EXPECT_EQ((*env)->height, 4);
}

TEST(DecodeEnvironment, TruncatedExrIsInvalidOptionNotInternal) {
  const std::string exr = tiny_exr();
  auto env = decode_environment(exr.substr(0, exr.size() / 2), {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption) << env.error().detail;
  EXPECT_EQ(env.error().field, "environment");
}

TEST(DecodeEnvironment, RadianceMagicWithoutHeaderIsInvalidOptionNotInternal) {
  auto env = decode_environment("#?RGBE\n\n-Y 4 +X 8\n", {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption) << env.error().detail;
  EXPECT_EQ(env.error().field, "environment");
}

// An EXR header attribute declaring 800 MB in a tiny file: OpenEXR would allocate the declared
// size before reading (the environment fuzz target's out-of-memory finding); refused from the
// header, as a 422.
TEST(DecodeEnvironment, ExrAttributeSizePastTheEndIsRefusedFromTheHeader) {
  std::string exr("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  exr += std::string("comments\0string\0", 16);
  exr += std::string("\x00\x00\x32\x30", 4);  // 0x30320000 bytes = 808 MB
  exr += "short";
  auto env = decode_environment(exr, {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption);
  EXPECT_NE(env.error().detail.find("past the end of the file"), std::string::npos)
      << env.error().detail;
}

TEST(DecodeEnvironment, MultiPartExrIsRefusedFromTheHeader) {
  std::string exr = tiny_exr();
  exr[5] = static_cast<char>(exr[5] | 0x10);  // version flags: multi-part
  auto env = decode_environment(exr, {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption);
  EXPECT_NE(env.error().detail.find("single-part"), std::string::npos) << env.error().detail;
}

}  // namespace
