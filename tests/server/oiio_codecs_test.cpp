// server/oiio_codecs: OpenImageIO's codecs come from their module, loaded once, and the swatchd
// binary itself starts without loading OpenImageIO (what serve and every worker save at start);
// serve loads it in the background only once a render worker is ready.
#include "server/oiio_codecs.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include "serve_process.hpp"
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

TEST(OiioCodecs, ServeLoadsTheModuleOnceAWorkerIsReady) {
  // LD_DEBUG=libs: every process (serve, its worker) reports the constructors it runs, each line
  // prefixed by its pid. serve's own load of the module must come after a worker's ready line:
  // the module's constructors take no CPU from the workers' start, and its load, at normal
  // priority, holds the loader's locks only briefly (oiio_codecs.hpp).
  swatchd::testkit::ServeProcess serve({"--workers", "1"}, {{"LD_DEBUG", "libs"}});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  const std::string init = std::to_string(serve.pid()) + ":\tcalling init: ";
  const auto loaded_at = [&](const std::string& log) {
    for (auto at = log.find(init); at != std::string::npos; at = log.find(init, at + 1)) {
      const auto end = log.find('\n', at);
      if (log.substr(at, end - at).find(sv::kOiioModuleName) != std::string::npos) return at;
    }
    return std::string::npos;
  };
  std::string log = serve.log();
  for (int i = 0; i < 1500 && loaded_at(log) == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    log = serve.log();
  }
  const auto module = loaded_at(log);
  ASSERT_NE(module, std::string::npos) << "serve did not load " << sv::kOiioModuleName;
  const auto ready = log.find("swatchd: render worker ");
  ASSERT_NE(ready, std::string::npos);
  ASSERT_NE(log.find(" ready", ready), std::string::npos);
  EXPECT_LT(log.find(" ready", ready), module) << "the module loaded before a worker was ready";
}

}  // namespace
