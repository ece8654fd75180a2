// compute/environment_cache: a hit returns the same prefiltered environment, other settings
// prefilter again, the limit evicts the least recently used entry, a map file is read only on a
// miss, and an unknown built-in name is an invalid option.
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

RenderSettings uploaded(std::shared_ptr<const EnvironmentImage> map) {
  RenderSettings s;
  s.custom_environment = std::move(map);
  return s;
}

RenderSettings builtin(const std::string& name) {
  RenderSettings s;
  s.environment = name;
  return s;
}

TEST(EnvironmentCache, ASecondRequestForTheSameMapAndSettingsIsAHit) {
  EnvironmentCache cache(probe_device(), {});
  const auto map = uniform_map("test:a");
  auto first = cache.get(uploaded(map), small());
  ASSERT_TRUE(first) << first.error().detail;
  auto second = cache.get(uploaded(map), small());
  ASSERT_TRUE(second) << second.error().detail;
  EXPECT_EQ(first->get(), second->get());
  auto white = cache.get(builtin("white"), small());
  ASSERT_TRUE(white) << white.error().detail;
  EXPECT_EQ(white->get(), cache.get(builtin("white"), small())->get());
  EXPECT_NE(white->get(), first->get());
}

TEST(EnvironmentCache, ARotationIsTheSamePrefilteredEntry) {
  EnvironmentCache cache(probe_device(), {});
  RenderSettings s = uploaded(uniform_map("test:rotation"));
  auto first = cache.get(s, small());
  ASSERT_TRUE(first) << first.error().detail;
  for (const double degrees : {90.0, -33.5, 360.0}) {
    s.environment_rotation = degrees;
    auto turned = cache.get(s, small());
    ASSERT_TRUE(turned) << turned.error().detail;
    EXPECT_EQ(turned->get(), first->get()) << degrees;  // the lookups turn, not the maps
  }
  RenderSettings sky = builtin("sky");
  auto a = cache.get(sky, small());
  sky.environment_rotation = 180;
  ASSERT_TRUE(a) << a.error().detail;
  EXPECT_EQ(cache.get(sky, small())->get(), a->get());
}

TEST(EnvironmentCache, OtherPrefilterSettingsAreAnotherEntry) {
  EnvironmentCache cache(probe_device(), {});
  const auto map = uniform_map("test:b");
  auto a = cache.get(uploaded(map), small(4));
  auto b = cache.get(uploaded(map), small(8));
  ASSERT_TRUE(a && b);
  EXPECT_NE(a->get(), b->get());
}

TEST(EnvironmentCache, EvictsTheLeastRecentlyUsedEntry) {
  EnvironmentCache cache(probe_device(), {}, /*max_prefiltered=*/2);
  const auto a = uniform_map("test:lru-a"), b = uniform_map("test:lru-b"),
             c = uniform_map("test:lru-c");
  std::weak_ptr<const PrefilteredEnvironment> a_entry, b_entry;
  {
    auto pa = cache.get(uploaded(a), small());
    auto pb = cache.get(uploaded(b), small());
    ASSERT_TRUE(pa && pb);
    a_entry = *pa;
    b_entry = *pb;
  }
  ASSERT_TRUE(cache.get(uploaded(a), small()));  // a is now the most recent
  ASSERT_TRUE(cache.get(uploaded(c), small()));  // evicts b
  EXPECT_FALSE(a_entry.expired());
  EXPECT_TRUE(b_entry.expired());
}

TEST(EnvironmentCache, AMapFileIsReadOnlyOnAMiss) {
  int reads = 0;
  EnvironmentCache cache(probe_device(), [&](const EnvironmentFile& f) {
    ++reads;
    return api::Expected<std::shared_ptr<const EnvironmentImage>>(uniform_map(f.key));
  });
  RenderSettings s;
  s.environment = "hall";
  s.environment_file = EnvironmentFile{"/maps/hall.hdr", "dir:hall.hdr:1:1", 64};
  ASSERT_TRUE(cache.get(s, small()));
  ASSERT_TRUE(cache.get(s, small()));
  EXPECT_EQ(reads, 1);
  ASSERT_TRUE(cache.get(s, small(8)));  // other settings: read again to prefilter again
  EXPECT_EQ(reads, 2);
  s.environment_file->key = "dir:hall.hdr:2:2";  // the file changed
  ASSERT_TRUE(cache.get(s, small()));
  EXPECT_EQ(reads, 3);
}

TEST(EnvironmentCache, AMapFileWithoutALoaderIsAnInternalError) {
  EnvironmentCache cache(probe_device(), {});
  RenderSettings s;
  s.environment_file = EnvironmentFile{"/maps/hall.hdr", "dir:hall.hdr:1:1", 64};
  auto r = cache.get(s, small());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, api::ErrorCode::Internal);
}

TEST(EnvironmentCache, AnUnknownBuiltInNameIsAnInvalidOption) {
  EnvironmentCache cache(probe_device(), {});
  auto r = cache.get(builtin("no-such-map"), small());
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, api::ErrorCode::InvalidOption);
  EXPECT_EQ(r.error().field, "environment");
}

}  // namespace
}  // namespace swatchd::compute
