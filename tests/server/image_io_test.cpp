// decode_environment on broken files: the client's bad bytes are a 422 naming the environment,
// never an internal error (found by the environment fuzz target, docs/fuzzing.md).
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

}  // namespace
