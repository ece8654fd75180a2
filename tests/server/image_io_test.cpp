// decode_environment on broken files: the client's bad bytes are a 422 naming the environment,
// never an internal error, and a hostile header is refused before OpenEXR allocates for it (both
// found by the environment fuzz target, docs/fuzzing.md).
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "server/image_io.hpp"
#include "tests/support/build_paths.hpp"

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

// The environment fuzz target's second out-of-memory finding: a channel list whose entries run
// past the size it declares. OpenEXR reads a chlist entry by entry, not by its size, so it then
// read the next attribute from the wrong offset and allocated the 1.7 GB that "size" said.
TEST(DecodeEnvironment, ExrChannelListLongerThanItsSizeIsRefusedFromTheHeader) {
  std::string exr("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  exr += std::string("channels\0chlist\0", 16);
  exr += std::string("\x12\x00\x00\x00", 4);  // 18 bytes, but the entry and its end take 19
  exr += std::string("R\0", 2) + std::string(16, '\x01') + std::string("\0", 1);
  exr += std::string("\0", 1);
  auto env = decode_environment(exr, {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption);
  EXPECT_NE(env.error().detail.find("attribute channels"), std::string::npos) << env.error().detail;
}

// A fixed-size type is read by its layout whatever the attribute declares: a box2i of 4 bytes
// would shift every later attribute by 12.
TEST(DecodeEnvironment, ExrFixedSizeAttributeOfTheWrongSizeIsRefused) {
  std::string exr("\x76\x2f\x31\x01\x02\x00\x00\x00", 8);
  exr += std::string("dataWindow\0box2i\0", 17);
  exr += std::string("\x04\x00\x00\x00", 4) + std::string(4, '\0') + std::string("\0", 1);
  auto env = decode_environment(exr, {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_NE(env.error().detail.find("a box2i attribute of 4 bytes, not 16"), std::string::npos)
      << env.error().detail;
}

// OpenEXR sizes its offset table from the data window before OIIO sees the image's size.
TEST(DecodeEnvironment, ExrDataWindowPastTheSideLimitIsRefusedFromTheHeader) {
  swatchd::api::Limits limits;
  limits.max_environment_side = 4;
  auto env = decode_environment(tiny_exr(), limits, "k");  // 8 x 4
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption);
  EXPECT_NE(env.error().detail.find("a data window of 8 x 4 pixels"), std::string::npos)
      << env.error().detail;
}

// The environment fuzz target's heap overflow (docs/fuzzing.md, finding 5): line offsets that
// OpenEXR follows to before the file, which OIIO 2.4's IOMemReader read from outside its buffer.
// Under ASan (deploy/test-sanitizers.sh asan) a read outside the bytes fails this test; in any
// build the file must be refused as the client's bad file.
TEST(DecodeEnvironment, ExrLineOffsetsBeforeTheFileAreRefusedWithoutReadingOutsideIt) {
  const std::string path = std::string(swatchd::test::source_dir()) +
                           "/tests/fuzz/regressions/environment/exr_negative_line_offset_overflow";
  std::ifstream f(path, std::ios::binary);
  ASSERT_TRUE(f) << path;
  const std::string exr((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  auto env = decode_environment(exr, {}, "k");
  ASSERT_FALSE(env.ok());
  EXPECT_EQ(env.error().code, ErrorCode::InvalidOption) << env.error().detail;
  EXPECT_EQ(env.error().field, "environment");
}

}  // namespace
