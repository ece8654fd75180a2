// The JSON readers (api/json_read.hpp): the depth pre-scan (threat T2 of docs/threats.md), run
// before any parser recurses and enforced by load_gltf, and the typed readers with JSON pointers.
#include <array>
#include <cstdint>
#include <string>

#include <gtest/gtest.h>

#include "api/gltf_upload.hpp"
#include "api/json_read.hpp"
#include "tests/api/upload_test_support.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using namespace swatchd;
using namespace swatchd::upload_test;

// A glTF whose total nesting depth is exactly `depth` (root object = 1, materials array = 2,
// material object = 3, extras arrays from 4 on).
std::string gltf_with_depth(int depth) {
  std::string extras;
  for (int i = 3; i < depth; ++i) extras += '[';
  for (int i = 3; i < depth; ++i) extras += ']';
  if (extras.empty()) extras = "0";
  return R"({"asset":{"version":"2.0"},"materials":[{"name":"deep","extras":)" + extras + "}]}";
}

TEST(JsonRead, JsonDepthCountsBracketsOutsideStrings) {
  EXPECT_EQ(api::json_depth("", 64), 0);
  EXPECT_EQ(api::json_depth("{}", 64), 1);
  EXPECT_EQ(api::json_depth(R"({"a":[{"b":[]}]})", 64), 4);
  EXPECT_EQ(api::json_depth(R"({"a":"[[[[{{{{"})", 64), 1);
  EXPECT_EQ(api::json_depth(R"({"a":"\"[[[[","b":[1]})", 64), 2);
  EXPECT_EQ(api::json_depth(R"(["\\",[[]]])", 64), 3);
  EXPECT_EQ(api::json_depth(std::string(100, '['), 10), 11);  // stops at limit + 1
}

TEST(JsonRead, AcceptsJsonDepth64) {
  EXPECT_EQ(api::json_depth(gltf_with_depth(64), 64), 64);
  auto r = load(gltf_text(gltf_with_depth(64)));
  ASSERT_TRUE(r.ok()) << r.error().detail;
  EXPECT_EQ(r->materials.at(0).name, "deep");
}

TEST(JsonRead, RejectsJsonDepth65NamingTheLimit) {
  auto r = load(gltf_text(gltf_with_depth(65)));
  EXPECT_ERROR(r, ErrorCode::LimitExceeded);
  EXPECT_NE(r.error().detail.find("max_json_depth"), std::string::npos) << r.error().detail;
}

TEST(JsonRead, RejectsDeepNestingOf10kAnd1MWithoutCrashing) {
  for (int n : {10'000, 1'000'000}) {
    auto r = load(gltf_text(gltf_with_depth(n)));
    EXPECT_ERROR(r, ErrorCode::LimitExceeded);
    auto raw = load(gltf_text(std::string(static_cast<std::size_t>(n), '[')));
    EXPECT_ERROR(raw, ErrorCode::LimitExceeded);
    auto glb = load(glb_bytes(test::make_glb(std::string(static_cast<std::size_t>(n), '['))));
    EXPECT_ERROR(glb, ErrorCode::LimitExceeded);
  }
}

TEST(JsonRead, HonoursAConfiguredDepthLimit) {
  api::Limits l;
  l.max_json_depth = 8;
  EXPECT_TRUE(api::load_gltf(gltf_text(gltf_with_depth(8)), l).ok());
  EXPECT_FALSE(api::load_gltf(gltf_text(gltf_with_depth(9)), l).ok());
}

// ---- typed readers ------------------------------------------------------------------------------

TEST(JsonRead, PointersEscapeTildeAndSlash) {
  EXPECT_EQ(api::upload::at("/materials", std::size_t{2}), "/materials/2");
  EXPECT_EQ(api::upload::at("/extensions", "a/b~c"), "/extensions/a~1b~0c");
  EXPECT_EQ(api::upload::at("", "asset"), "/asset");
}

TEST(JsonRead, UintAcceptsIntegralFloatsAndRejectsTheRestNamingTheField) {
  using api::upload::as_uint;
  std::uint64_t out = 0;
  EXPECT_FALSE(as_uint(Json(7), "/p", "n", 10, out).has_value());
  EXPECT_EQ(out, 7u);
  EXPECT_FALSE(as_uint(Json(3.0), "/p", "n", 10, out).has_value());
  EXPECT_EQ(out, 3u);
  for (const Json& bad : {Json(-1), Json(1.5), Json("1"), Json(11), Json(nullptr)}) {
    const auto err = as_uint(bad, "/p", "n", 10, out);
    ASSERT_TRUE(err.has_value()) << bad.dump();
    EXPECT_EQ(err->code, ErrorCode::InvalidGltf);
    EXPECT_EQ(err->pointer, "/p");
    EXPECT_EQ(err->detail.rfind("n = ", 0), 0u) << err->detail;
  }
}

TEST(JsonRead, FactorArrayErrorsPointAtTheElement) {
  std::array<float, 3> out{};
  const Json obj = {{"c", {0.5, 2, 0}}};
  const auto err = api::upload::read_factor_array(obj, "c", "/m", 0.0, 1.0, out);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(err->pointer, "/m/c/1");
  EXPECT_NE(err->detail.find("c[1] = 2"), std::string::npos) << err->detail;
  EXPECT_FALSE(api::upload::read_factor_array(Json::object(), "c", "/m", 0.0, 1.0, out));
}

}  // namespace
