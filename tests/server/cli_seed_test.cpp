// `swatchd seed DIR` as the build runs it, then a first `swatchd render` with an empty cache
// folder and that seed: the render reads the GGX table and the prefiltered default environment
// from the seed (nothing of them is computed, so nothing is written to the cache folder), and
// with SWATCHD_SEED_DIR=none it computes and keeps both. The images are the same either way.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/build_paths.hpp"
#include "tests/support/gltf_fixtures.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;
using swatchd::test::TempDir;

struct Outcome {
  int code = -1;
  std::string out;  // stdout and stderr
};

Outcome shell(const std::string& cmd) {
  Outcome r;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Names in `dir` that start with `prefix`.
int count(const fs::path& dir, const std::string& prefix) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().filename().string().rfind(prefix, 0) == 0) ++n;
  return n;
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `swatchd render` of one plain material at the default quality (the seed's settings).
Outcome render(const fs::path& input, const fs::path& out, const fs::path& cache,
               const std::string& seed) {
  return shell("env MESA_SHADER_CACHE_DISABLE=true SWATCHD_PIPELINE_CACHE_DIR=" + cache.string() +
               " SWATCHD_SEED_DIR=" + seed + " " + swatchd::test::swatchd_binary() + " render " +
               input.string() + " --out " + out.string() + " --size 32 --no-progress");
}

TEST(CliSeed, AFirstRenderReadsTheSeedInsteadOfComputingIt) {
  TempDir dir{"swatchd-cli-seed-", true};
  const fs::path seed = dir.path / "seed";
  const Outcome made =
      shell(std::string(swatchd::test::swatchd_binary()) + " seed " + seed.string());
  ASSERT_EQ(made.code, 0) << made.out;
  EXPECT_NE(made.out.find("files"), std::string::npos) << made.out;
  EXPECT_EQ(count(seed, "ggx-table.bin"), 1) << made.out;
  EXPECT_EQ(count(seed, "environment-builtin-studio-"), 1) << made.out;
  EXPECT_GE(count(seed, "spirv-"), 2) << "the prefilter's, the table's and the first variant's";

  swatchd::test::GltfBuilder b;
  b.material("red").base_color(1, 0, 0, 1);
  const fs::path input = dir.path / "red.glb";
  std::ofstream(input, std::ios::binary) << b.glb();

  const Outcome seeded =
      render(input, dir.path / "out-seeded", dir.path / "cache-seeded", seed.string());
  ASSERT_EQ(seeded.code, 0) << seeded.out;
  EXPECT_EQ(count(dir.path / "cache-seeded", "ggx-table.bin"), 0) << "read from the seed";
  EXPECT_EQ(count(dir.path / "cache-seeded", "environment-"), 0) << "read from the seed";

  const Outcome plain = render(input, dir.path / "out-plain", dir.path / "cache-plain", "none");
  ASSERT_EQ(plain.code, 0) << plain.out;
  EXPECT_EQ(count(dir.path / "cache-plain", "ggx-table.bin"), 1) << "computed and kept";
  EXPECT_EQ(count(dir.path / "cache-plain", "environment-builtin-studio-"), 1);

  int images = 0;
  for (const auto& e : fs::directory_iterator(dir.path / "out-plain")) {
    if (e.path().extension() != ".png") continue;
    ++images;
    EXPECT_EQ(bytes(e.path()), bytes(dir.path / "out-seeded" / e.path().filename()))
        << e.path().filename();
  }
  EXPECT_GE(images, 1);
}

TEST(CliSeed, WithoutAFolderItSaysHowToUseIt) {
  const Outcome r = shell(std::string(swatchd::test::swatchd_binary()) + " seed");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("usage: swatchd seed DIR"), std::string::npos) << r.out;
}

}  // namespace
