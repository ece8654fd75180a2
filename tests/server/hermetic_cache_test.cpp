// Every swatchd that test_server starts (serve, render, their workers) keeps its pipeline cache
// in the build tree, never in the user's ~/.cache: a global test environment sets
// SWATCHD_PIPELINE_CACHE_DIR before any test runs, and spawned processes inherit it. A caller's
// own value (a CI that wants the cache elsewhere, or "none") is kept.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

namespace {

class HermeticCache final : public ::testing::Environment {
 public:
  void SetUp() override { ::setenv("SWATCHD_PIPELINE_CACHE_DIR", SWATCHD_TEST_CACHE_DIR, 0); }
};

const auto* const kRegistered = ::testing::AddGlobalTestEnvironment(new HermeticCache);

TEST(HermeticCache, SpawnedServersCacheInsideTheBuildTree) {
  ASSERT_NE(kRegistered, nullptr);
  const char* dir = std::getenv("SWATCHD_PIPELINE_CACHE_DIR");
  ASSERT_NE(dir, nullptr);
  const char* home = std::getenv("HOME");
  if (home != nullptr && *home != '\0') {
    EXPECT_NE(std::string(dir).rfind(std::string(home) + "/.cache", 0), 0u) << dir;
  }
}

}  // namespace
