// ResultCache alone: the memory LRU's byte bound, the disk level that survives a new instance,
// its bound, damaged files, and the content key (every option and every uploaded byte counts).
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "api/option_table.hpp"
#include "server/result_cache.hpp"
#include "server/result_cache_key.hpp"

namespace {

using swatchd::server::CachedResult;
using swatchd::server::ResultCache;
using swatchd::server::ResultCacheConfig;
namespace sv = swatchd::server;

std::string key_of(int i) {
  return sv::sha256_hex(std::to_string(i));
}

CachedResult result_of(std::size_t body_bytes, char fill) {
  return CachedResult{std::string(body_bytes, fill), "image/png", {{"Swatch-Grid-Rows", "1"}}};
}

// A fresh, empty folder under the system's temporary one, removed at the end.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    path = std::filesystem::temp_directory_path() /
           ("swatchd-result-cache-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
};

TEST(ResultCache, MissThenHitReturnsTheStoredResult) {
  ResultCache cache({1 << 20, "", 0});
  EXPECT_FALSE(cache.get(key_of(1)));
  cache.put(key_of(1), result_of(100, 'a'));
  const auto hit = cache.get(key_of(1));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->body, std::string(100, 'a'));
  EXPECT_EQ(hit->content_type, "image/png");
  ASSERT_EQ(hit->headers.size(), 1u);
  EXPECT_EQ(hit->headers[0].first, "Swatch-Grid-Rows");
  EXPECT_EQ(cache.stats().hits, 1u);
  EXPECT_EQ(cache.stats().misses, 1u);
}

TEST(ResultCache, MemoryStaysWithinItsByteBoundEvictingTheLeastRecentlyUsed) {
  const auto one = sv::result_bytes(result_of(1000, 'x'));
  ResultCache cache({3 * one, "", 0});
  for (int i = 0; i < 3; ++i) cache.put(key_of(i), result_of(1000, 'x'));
  ASSERT_TRUE(cache.get(key_of(0)));  // 0 is now the most recent; 1 the least
  cache.put(key_of(3), result_of(1000, 'x'));
  EXPECT_LE(cache.stats().memory_bytes, 3 * one);
  EXPECT_TRUE(cache.get(key_of(0)));
  EXPECT_FALSE(cache.get(key_of(1)));
  EXPECT_TRUE(cache.get(key_of(2)));
  EXPECT_TRUE(cache.get(key_of(3)));
  EXPECT_EQ(cache.stats().evictions, 1u);
}

TEST(ResultCache, ResultLargerThanTheBoundIsNotKeptInMemory) {
  ResultCache cache({100, "", 0});
  cache.put(key_of(1), result_of(1000, 'x'));
  EXPECT_FALSE(cache.get(key_of(1)));
  EXPECT_EQ(cache.stats().memory_bytes, 0u);
}

TEST(ResultCache, RejectsKeysThatAreNotHexDigests) {
  ResultCache cache({1 << 20, "", 0});
  cache.put("../../etc/passwd", result_of(10, 'x'));
  EXPECT_FALSE(cache.get("../../etc/passwd"));
  EXPECT_EQ(cache.stats().memory_entries, 0u);
}

TEST(ResultCache, DiskLevelSurvivesANewInstance) {
  TempDir dir;
  {
    ResultCache cache({1 << 20, dir.path.string(), 1 << 20});
    cache.put(key_of(7), result_of(500, 'q'));
  }
  ResultCache again({1 << 20, dir.path.string(), 1 << 20});
  EXPECT_EQ(again.stats().disk_entries, 1u);
  const auto hit = again.get(key_of(7));
  ASSERT_TRUE(hit);
  EXPECT_EQ(hit->body, std::string(500, 'q'));
  EXPECT_EQ(again.stats().disk_hits, 1u);
  // No temporary file is left beside the result.
  for (const auto& e : std::filesystem::directory_iterator(dir.path))
    EXPECT_EQ(e.path().extension(), ".result") << e.path();
}

TEST(ResultCache, DiskStaysWithinItsByteBound) {
  TempDir dir;
  const auto one = sv::serialize_result(result_of(1000, 'd')).size();
  ResultCache cache({0, dir.path.string(), 2 * one + 10});
  for (int i = 0; i < 5; ++i) cache.put(key_of(i), result_of(1000, 'd'));
  std::uintmax_t on_disk = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path)) on_disk += e.file_size();
  EXPECT_LE(on_disk, 2 * one + 10);
  EXPECT_EQ(cache.stats().disk_entries, 2u);
  EXPECT_TRUE(cache.get(key_of(4)));
  EXPECT_FALSE(cache.get(key_of(0)));
  // A new instance with a smaller bound evicts down to it at start.
  ResultCache smaller({0, dir.path.string(), one + 10});
  EXPECT_EQ(smaller.stats().disk_entries, 1u);
}

TEST(ResultCache, DamagedDiskFileIsAMissAndIsRemoved) {
  TempDir dir;
  {
    ResultCache cache({0, dir.path.string(), 1 << 20});
    cache.put(key_of(3), result_of(300, 'z'));
  }
  const auto file = dir.path / (key_of(3) + ".result");
  ASSERT_TRUE(std::filesystem::exists(file));
  std::filesystem::resize_file(file, 100);  // a truncated write from elsewhere
  ResultCache cache({0, dir.path.string(), 1 << 20});
  EXPECT_FALSE(cache.get(key_of(3)));
  EXPECT_FALSE(std::filesystem::exists(file));
}

TEST(ResultCache, SerializedResultRoundTrips) {
  const CachedResult r{std::string("\0\n\x89PNG", 6), "image/webp", {{"A", "1"}, {"B", "two"}}};
  const auto back = sv::parse_result(sv::serialize_result(r));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->body, r.body);
  EXPECT_EQ(back->content_type, r.content_type);
  EXPECT_EQ(back->headers, r.headers);
  EXPECT_FALSE(sv::parse_result("swatchd-result 1\n{}\n"));
  EXPECT_FALSE(sv::parse_result("something else"));
}

TEST(ResultCacheKey, Sha256MatchesTheStandardTestVector) {
  EXPECT_EQ(sv::sha256_hex("abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
}

// ---- the key ------------------------------------------------------------------------------------

sv::SwatchRequest request_with(const swatchd::api::Params& params) {
  sv::SwatchRequest r;
  r.upload.kind = swatchd::api::Upload::Kind::GltfJson;
  r.upload.document = R"({"asset":{"version":"2.0"},"materials":[{"name":"a"}]})";
  r.upload.resources["tex/a.png"] = "PNGBYTES";
  r.params = params;
  return r;
}

std::string key(const sv::SwatchRequest& r, std::string_view version = "v1") {
  auto options = swatchd::api::parse_options(r.params, swatchd::api::Limits{});
  EXPECT_TRUE(options) << (options ? "" : options.error().detail);
  return sv::result_key(r, *options, version, "");
}

// A value other than the default for every option of the table: a new option must be added here,
// so that the key cannot silently ignore it.
const std::map<std::string, std::string> kOtherValue = {
    {"ior", "1.5"},
    {"material", "0"},
    {"size", "64"},
    {"environment", "white"},
    {"environment_rotation", "90"},
    {"background", "#102030"},
    {"tonemap", "aces"},
    {"format", "exr"},
    {"layout", "json"},
    {"model", "gltf"},
    {"strict", "true"},
    {"quality", "draft"},
    {"integrator", "monte-carlo"},
    {"samples", "7"},
    {"aa", "3"},
    {"env_width", "128"},
    {"prefilter_samples", "9"},
    {"specular_levels", "3"},
    {"precision", "fp64"},
    {"seed", "42"},
    {"lighting", "draft"},
    {"bounces", "5"},
    {"transmission_samples", "2"},
    {"png_compression", "9"},
    {"webp_quality", "80"},
    {"jpeg_quality", "70"},
    {"avif_quality", "70"},
};

TEST(ResultCacheKey, EveryOptionOfTheTableChangesTheKey) {
  const std::string base = key(request_with({}));
  std::set<std::string> seen{base};
  for (const auto& o : swatchd::api::kOptionTable) {
    if (o.name == "timeout_ms") {  // a deadline, not part of the image: the same key
      EXPECT_EQ(key(request_with({{"timeout_ms", "5000"}})), base);
      continue;
    }
    const auto other = kOtherValue.find(std::string(o.name));
    ASSERT_NE(other, kOtherValue.end()) << "no other value listed for option " << o.name;
    const std::string k = key(request_with({{std::string(o.name), other->second}}));
    EXPECT_TRUE(seen.insert(k).second) << o.name << "=" << other->second << " did not change it";
  }
}

TEST(ResultCacheKey, SpellingsOfOneRequestShareAKey) {
  EXPECT_EQ(key(request_with({{"ior", "1.5"}, {"size", "64"}})),
            key(request_with({{"size", "64"}, {"ior", "1.50"}})));
  EXPECT_EQ(key(request_with({})), key(request_with({{"size", "256"}, {"format", "png"}})));
}

TEST(ResultCacheKey, EveryUploadedByteChangesTheKey) {
  const auto base = request_with({});
  const std::string k0 = key(base);
  auto doc = base;
  doc.upload.document.back() = ' ';
  EXPECT_NE(key(doc), k0);
  auto part = base;
  part.upload.resources["tex/a.png"][3] ^= 1;
  EXPECT_NE(key(part), k0);
  auto renamed = base;
  renamed.upload.resources = {{"tex/b.png", "PNGBYTES"}};
  EXPECT_NE(key(renamed), k0);
  auto env = base;
  env.environment_bytes = "#?RADIANCE";
  EXPECT_NE(key(env), k0);
  auto env2 = env;
  (*env2.environment_bytes)[2] = 'X';
  EXPECT_NE(key(env2), key(env));
  auto glb = base;
  glb.upload.kind = swatchd::api::Upload::Kind::Glb;
  EXPECT_NE(key(glb), k0);
  // Moving a byte from one field to the next is a different request too.
  auto shifted = base;
  shifted.upload.resources = {{"tex/a.pngP", "NGBYTES"}};
  EXPECT_NE(key(shifted), k0);
}

TEST(ResultCacheKey, RendererVersionChangesTheKey) {
  EXPECT_NE(key(request_with({}), "v1"), key(request_with({}), "v2"));
}

}  // namespace
