// compute/environment_cache: a hit returns the same prefiltered environment, other settings
// prefilter again, the limit evicts the least recently used entry, and an unknown built-in
// name is an invalid option.
#include "compute/environment_cache.hpp"

#include <gtest/gtest.h>

#include "tests/compute/probe_device.hpp"

namespace swatchd::compute {
namespace {

PrefilterSettings small(int samples = 4) {
  PrefilterSettings p;
  p.max_base_width = 16;
  p.specular_levels = 2;
  p.samples = samples;
  p.irradiance_width = 8;
  return p;
}

// A 16 x 8 map of uniform radiance, identified by `key`.
std::shared_ptr<const EnvironmentImage> uniform_map(const std::string& key) {
  auto img = std::make_shared<EnvironmentImage>();
  img->width = 16;
  img->height = 8;
  img->rgb.assign(16 * 8 * 3, 1.0f);
  img->key = key;
  return img;
}

TEST(EnvironmentCache, ASecondRequestForTheSameMapAndSettingsIsAHit) {
  EnvironmentCache cache(probe_device());
  const auto map = uniform_map("test:a");
  auto first = cache.get("", map, small());
  ASSERT_TRUE(first) << first.error().detail;
  auto second = cache.get("", map, small());
  ASSERT_TRUE(second) << second.error().detail;
  EXPECT_EQ(first->get(), second->get());
  auto builtin = cache.get("white", nullptr, small());
  ASSERT_TRUE(builtin) << builtin.error().detail;
  EXPECT_EQ(builtin->get(), cache.get("white", nullptr, small())->get());
  EXPECT_NE(builtin->get(), first->get());
}

TEST(EnvironmentCache, OtherPrefilterSettingsAreAnotherEntry) {
  EnvironmentCache cache(probe_device());
  const auto map = uniform_map("test:b");
  auto a = cache.get("", map, small(4));
  auto b = cache.get("", map, small(8));
  ASSERT_TRUE(a && b);
  EXPECT_NE(a->get(), b->get());
}

TEST(EnvironmentCache, EvictsTheLeastRecentlyUsedEntry) {
  EnvironmentCache cache(probe_device(), /*max_prefiltered=*/2);
  const auto a = uniform_map("test:lru-a"), b = uniform_map("test:lru-b"),
             c = uniform_map("test:lru-c");
  std::weak_ptr<const PrefilteredEnvironment> a_entry, b_entry;
  {
    auto pa = cache.get("", a, small());
    auto pb = cache.get("", b, small());
    ASSERT_TRUE(pa && pb);
    a_entry = *pa;
    b_entry = *pb;
  }
  ASSERT_TRUE(cache.get("", a, small()));  // a is now the most recent
  ASSERT_TRUE(cache.get("", c, small()));  // evicts b
  EXPECT_FALSE(a_entry.expired());
  EXPECT_TRUE(b_entry.expired());
}

TEST(EnvironmentCache, AnUnknownBuiltInNameIsAnInvalidOption) {
  EnvironmentCache cache(probe_device());
  auto r = cache.get("no-such-map", nullptr, small());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, api::ErrorCode::InvalidOption);
  EXPECT_EQ(r.error().field, "environment");
}

}  // namespace
}  // namespace swatchd::compute
