// Samplers (api/sampler.hpp, api/texture_reader.hpp): glTF's enum values only, defaults when
// absent, and the one validator the server also uses.
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "api/sampler.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// ---- read from the upload
// -------------------------------------------------------------------------

TEST(Sampler, ReadsSamplersAndDefaults) {
  GltfBuilder b;
  const int s0 = b.sampler(Json::object());
  const int s1 = b.sampler({{"magFilter", 9728},
                            {"minFilter", 9984},
                            {"wrapS", 33071},
                            {"wrapT", 33648},
                            {"name", "n"}});
  const int s2 = b.sampler({{"minFilter", 9729.0}});  // an integral float is an integer
  const int img = b.image_embedded(test::make_png(2, 2));
  b.material().base_color_texture(b.texture(img, s1));
  b.texture(img);
  auto r = load(b.upload_glb());
  ASSERT_TRUE(r.ok()) << r.error().detail;
  ASSERT_EQ(r->samplers.size(), 3u);
  const api::SamplerSpec& d = r->samplers[static_cast<std::size_t>(s0)];
  EXPECT_EQ(d.mag_filter, 9729);
  EXPECT_EQ(d.min_filter, 9987);
  EXPECT_EQ(d.wrap_s, 10497);
  EXPECT_EQ(d.wrap_t, 10497);
  const api::SamplerSpec& n = r->samplers[static_cast<std::size_t>(s1)];
  EXPECT_EQ(n.mag_filter, api::SamplerSpec::kNearest);
  EXPECT_EQ(n.min_filter, api::SamplerSpec::kNearestMipmapNearest);
  EXPECT_EQ(n.wrap_s, api::SamplerSpec::kClampToEdge);
  EXPECT_EQ(n.wrap_t, api::SamplerSpec::kMirroredRepeat);
  EXPECT_EQ(r->samplers[static_cast<std::size_t>(s2)].min_filter, api::SamplerSpec::kLinear);
  EXPECT_EQ(r->textures[0].sampler, s1);
  EXPECT_EQ(r->textures[1].sampler, -1);  // the default SamplerSpec{}
}

TEST(Sampler, RejectsSamplerValuesOutsideTheGltfEnums) {
  const std::pair<const char*, Json> cases[] = {
      {"magFilter", 9984},  // a mipmap filter is not a magnification filter
      {"magFilter", 0},    {"minFilter", 9730}, {"minFilter", "9729"},
      {"wrapS", 10496},    {"wrapT", -1},       {"wrapT", 33071.5},
  };
  for (const auto& [key, value] : cases) {
    SCOPED_TRACE(std::string(key) + " = " + value.dump());
    GltfBuilder b;
    b.material();
    b.sampler(Json::object());
    b.sampler({{key, value}});
    auto r = load(b.upload_gltf());
    expect_rejected(r, std::string("/samplers/1/") + key, key, "is not one of");
  }
  GltfBuilder b;
  b.material();
  b.patch("/samplers", Json::array({1}));
  auto r = load(b.upload_gltf());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().pointer, "/samplers/0");
}

// ---- the validator ------------------------------------------------------------------------------

TEST(Sampler, ValidatorKnowsExactlyTheGltfEnumValues) {
  using S = api::SamplerSpec;
  for (int v : {S::kNearest, S::kLinear}) EXPECT_TRUE(api::is_mag_filter(v)) << v;
  for (int v : {S::kNearestMipmapNearest, S::kLinearMipmapNearest, S::kNearestMipmapLinear,
                S::kLinearMipmapLinear, 0, -1, S::kRepeat})
    EXPECT_FALSE(api::is_mag_filter(v)) << v;
  for (int v : {S::kNearest, S::kLinear, S::kNearestMipmapNearest, S::kLinearMipmapNearest,
                S::kNearestMipmapLinear, S::kLinearMipmapLinear})
    EXPECT_TRUE(api::is_min_filter(v)) << v;
  for (int v : {9730, 9983, 9988, S::kClampToEdge}) EXPECT_FALSE(api::is_min_filter(v)) << v;
  for (int v : {S::kClampToEdge, S::kMirroredRepeat, S::kRepeat}) EXPECT_TRUE(api::is_wrap(v)) << v;
  for (int v : {10496, 33070, S::kLinear}) EXPECT_FALSE(api::is_wrap(v)) << v;
  EXPECT_EQ(api::mag_filter_values().size(), 2u);
  EXPECT_EQ(api::min_filter_values().size(), 6u);
  EXPECT_EQ(api::wrap_values().size(), 3u);
  EXPECT_STREQ(api::wrap_values()[1].name, "MIRRORED_REPEAT");
}

TEST(Sampler, ValidOrDefaultReplacesOnlyTheInvalidFields) {
  using S = api::SamplerSpec;
  const S valid{S::kNearest, S::kNearestMipmapLinear, S::kClampToEdge, S::kMirroredRepeat};
  const S kept = api::valid_or_default(valid);
  EXPECT_EQ(kept.mag_filter, S::kNearest);
  EXPECT_EQ(kept.min_filter, S::kNearestMipmapLinear);
  EXPECT_EQ(kept.wrap_s, S::kClampToEdge);
  EXPECT_EQ(kept.wrap_t, S::kMirroredRepeat);
  // A mipmap mode is no magnification filter; 0 and 1 are no GL codes at all.
  const S bad{S::kLinearMipmapNearest, 0, 1, S::kClampToEdge};
  const S fixed = api::valid_or_default(bad);
  EXPECT_EQ(fixed.mag_filter, S::kLinear);
  EXPECT_EQ(fixed.min_filter, S::kLinearMipmapLinear);
  EXPECT_EQ(fixed.wrap_s, S::kRepeat);
  EXPECT_EQ(fixed.wrap_t, S::kClampToEdge);
}

}  // namespace
