// server/oiio_codecs: OpenImageIO's codecs come from their module, loaded once, and the swatchd
// binary itself starts without loading OpenImageIO (what serve and every worker save at start).
#include "server/oiio_codecs.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tests/support/build_paths.hpp"

namespace {

namespace sv = swatchd::server;

TEST(OiioCodecs, TheModuleLoadsOnceWithThisBuildsTable) {
  auto first = sv::oiio_codecs();
  ASSERT_TRUE(first) << first.error().detail;
  auto again = sv::oiio_codecs();
  ASSERT_TRUE(again);
  EXPECT_EQ(*first, *again) << "loaded once";
  EXPECT_EQ((*first)->version, sv::kOiioCodecsVersion);
  // An EXR through the module's writer and back through its reader, exactly (halves of 0.25).
  std::vector<float> rgba(8 * 4 * 4);
  for (std::size_t i = 0; i < rgba.size(); ++i) rgba[i] = 0.25f * float(i % 5);
  auto exr = sv::encode_exr(rgba.data(), 8, 4);
  ASSERT_TRUE(exr) << exr.error().detail;
  auto back = sv::decode_image(*exr);
  ASSERT_TRUE(back) << back.error().detail;
  EXPECT_EQ(back->width, 8);
  EXPECT_EQ(back->height, 4);
  ASSERT_EQ(back->channels, 4);
  EXPECT_EQ(back->pixels, rgba);
}

TEST(OiioCodecs, SwatchdStartsWithoutLoadingOpenImageIo) {
  // The dynamic loader's own account of what it loads (LD_DEBUG=libs, on stderr).
  const std::string cmd =
      "LD_DEBUG=libs " + std::string(swatchd::test::swatchd_binary()) + " --help 2>&1 >/dev/null";
  FILE* p = ::popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string log;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) log.append(buf, n);
  ::pclose(p);
  ASSERT_NE(log.find("libstdc++"), std::string::npos) << "LD_DEBUG gave no account:\n" << log;
  EXPECT_EQ(log.find("libOpenImageIO"), std::string::npos) << log;
}

}  // namespace
