// The maps of --env-dir: the server finds a name with a stat(), and the renderer's one environment
// cache reads a file only when it misses (server/environment_files.hpp,
// compute/environment_cache.hpp).
#include "server/environment_files.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>

#include "server/swatch_service.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace swatchd::server {
namespace {

namespace fs = std::filesystem;

// A uniform Radiance .hdr of w x h, flat scanlines of RGBE (v, v, v, 129): radiance v/128.
std::string uniform_hdr(int w, int h, unsigned char v = 128) {
  std::string out = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " + std::to_string(h) + " +X " +
                    std::to_string(w) + "\n";
  const char texel[4] = {char(v), char(v), char(v), char(129)};
  for (int i = 0; i < w * h; ++i) out.append(texel, 4);
  return out;
}

class EnvDir : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("swatchd-envdir-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void write(const std::string& name, const std::string& bytes) {
    std::ofstream(dir_ / name, std::ios::binary) << bytes;
  }
  fs::path dir_;
};

TEST_F(EnvDir, ListsTheStemsOfHdrAndExrFilesSorted) {
  write("b.hdr", uniform_hdr(4, 2));
  write("a.exr", "x");
  write("notes.txt", "x");
  EXPECT_EQ(environment_file_names(dir_.string()), (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(environment_file_names("").empty());
}

TEST_F(EnvDir, FindsANameWithoutReadingItAndKeysItByContent) {
  EXPECT_FALSE(find_environment_file(dir_.string(), "hall", {}));
  write("hall.hdr", uniform_hdr(4, 2));
  api::Limits limits;
  limits.max_environment_side = 512;
  const auto first = find_environment_file(dir_.string(), "hall", limits);
  ASSERT_TRUE(first);
  EXPECT_EQ(fs::path(first->path), dir_ / "hall.hdr");
  EXPECT_EQ(first->max_side, 512);
  write("hall.hdr", uniform_hdr(8, 4));  // new content, new size: a new key
  const auto second = find_environment_file(dir_.string(), "hall", limits);
  ASSERT_TRUE(second);
  EXPECT_NE(first->key, second->key);
  EXPECT_FALSE(find_environment_file("", "hall", limits));
}

TEST_F(EnvDir, LoadsAFileWithinItsSideLimit) {
  write("hall.hdr", uniform_hdr(8, 4));
  auto file = find_environment_file(dir_.string(), "hall", {});
  ASSERT_TRUE(file);
  auto image = load_environment_file(*file);
  ASSERT_TRUE(image) << image.error().detail;
  EXPECT_EQ((*image)->width, 8);
  EXPECT_EQ((*image)->key, file->key);
  EXPECT_NEAR((*image)->rgb[0], 1.0, 1e-6);
  file->max_side = 4;
  auto refused = load_environment_file(*file);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().code, api::ErrorCode::LimitExceeded);
  file->path = (dir_ / "missing.hdr").string();
  EXPECT_FALSE(load_environment_file(*file));
}

TEST_F(EnvDir, NotAMapIsAProblemNamingTheEnvironment) {
  write("hall.hdr", "not an image");
  auto file = find_environment_file(dir_.string(), "hall", {});
  ASSERT_TRUE(file);
  auto refused = load_environment_file(*file);
  ASSERT_FALSE(refused);
  EXPECT_EQ(refused.error().field, "environment");
}

// The whole path: a request names the map, the renderer reads it once and serves every later
// request with the same prefilter settings from its cache; a changed file is read again.
TEST_F(EnvDir, TheRendererReadsAMapOnceAndAgainOnlyWhenItChanges) {
  std::atomic<int> reads{0};
  compute::RendererConfig rc;
  rc.load_environment_file = [&](const compute::EnvironmentFile& f) {
    ++reads;
    return load_environment_file(f);
  };
  auto renderer = compute::create_vulkan_renderer(rc);
  ASSERT_TRUE(renderer) << renderer.error().detail;
  ServiceConfig config;
  config.environment_dir = dir_.string();
  SwatchService service(**renderer, config);
  write("hall.hdr", uniform_hdr(16, 8, 64));  // radiance 0.5

  test::GltfBuilder b;
  b.material("mirror").base_color(0, 0, 0).metallic(0).roughness(0);
  SwatchRequest request;
  request.upload.document = b.gltf_json();
  request.params = {{"size", "16"}, {"ior", "0"}, {"environment", "hall"}, {"format", "exr"}};
  const auto mirror_centre = [&] {
    auto r = service.render(request);
    EXPECT_TRUE(r) << r.error().detail;
    return r ? r->images.linear.at(0).rgba[(8 * 16 + 8) * 4] : -1.0f;
  };
  EXPECT_NEAR(mirror_centre(), 0.5, 0.02);  // ior 0: f0 = 1, a mirror of radiance 0.5
  EXPECT_NEAR(mirror_centre(), 0.5, 0.02);
  EXPECT_EQ(reads.load(), 1);
  write("hall.hdr", uniform_hdr(32, 16, 128));  // radiance 1, and a new size: a new key
  EXPECT_NEAR(mirror_centre(), 1.0, 0.02);
  EXPECT_EQ(reads.load(), 2);
}

}  // namespace
}  // namespace swatchd::server
