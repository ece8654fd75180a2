// Output formats over HTTP (FakeRenderer): format=auto follows Accept and says Vary: Accept, the
// sheet and the json layout's images carry the format, jpeg with a transparent background is a 422
// naming both fields, and the result cache keeps formats apart.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "api/base64.hpp"
#include "http_harness.hpp"

namespace {

using nlohmann::json;
using swatchd::testkit::RunningServer;

constexpr const char* kTwoMaterials =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}},{"name":"blue","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[0,0,1,1]}}]})";

bool is_webp(const std::string& b) {
  return b.size() > 12 && b.substr(0, 4) == "RIFF" && b.substr(8, 4) == "WEBP";
}

TEST(HttpFormat, AutoFollowsAcceptAndVariesOnIt) {
  RunningServer s;
  auto client = s.client();
  auto webp = client->Post("/v1/swatches?size=32&format=auto",
                           {{"Accept", "image/avif,image/webp,*/*;q=0.8"}}, kTwoMaterials,
                           "model/gltf+json");
  ASSERT_TRUE(webp);
  ASSERT_EQ(webp->status, 200) << webp->body;
  EXPECT_EQ(webp->get_header_value("Content-Type"), "image/webp");
  EXPECT_EQ(webp->get_header_value("Vary"), "Accept");
  EXPECT_TRUE(is_webp(webp->body));

  auto png = client->Post("/v1/swatches?size=32&format=auto", {{"Accept", "*/*"}}, kTwoMaterials,
                          "model/gltf+json");
  ASSERT_TRUE(png);
  ASSERT_EQ(png->status, 200) << png->body;
  EXPECT_EQ(png->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(png->get_header_value("Vary"), "Accept");
  EXPECT_NE(png->get_header_value("ETag"), webp->get_header_value("ETag"));

  // A revalidation with the webp answer's tag but asking for png is not a 304.
  auto other =
      client->Post("/v1/swatches?size=32&format=auto",
                   {{"Accept", "image/png"}, {"If-None-Match", webp->get_header_value("ETag")}},
                   kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
  EXPECT_EQ(other->get_header_value("Content-Type"), "image/png");
  auto same =
      client->Post("/v1/swatches?size=32&format=auto",
                   {{"Accept", "image/webp"}, {"If-None-Match", webp->get_header_value("ETag")}},
                   kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->status, 304);
  EXPECT_EQ(same->get_header_value("Vary"), "Accept");
}

TEST(HttpFormat, AFixedFormatDoesNotVary) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?size=32&format=webp", {{"Accept", "image/png"}},
                              kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/webp");
  EXPECT_FALSE(res->has_header("Vary"));
}

TEST(HttpFormat, JsonLayoutImagesUseTheFormat) {
  RunningServer s;
  for (const std::string format : {"webp", "jpeg", "avif"}) {
    auto res = s.client()->Post("/v1/swatches?size=32&layout=json&format=" + format, kTwoMaterials,
                                "model/gltf+json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << res->body;
    const json m = json::parse(res->body);
    EXPECT_EQ(m["options"]["format"], format);
    ASSERT_EQ(m["swatches"].size(), 2u);
    for (const auto& sw : m["swatches"]) {
      EXPECT_EQ(sw["image"]["media_type"], "image/" + format);
      auto bytes = swatchd::api::base64_decode(sw["image"]["base64"].get<std::string>());
      ASSERT_TRUE(bytes.has_value());
      const std::string magic = format == "webp"   ? bytes->substr(8, 4)
                                : format == "jpeg" ? bytes->substr(0, 3)
                                                   : bytes->substr(4, 8);
      EXPECT_EQ(magic, format == "webp" ? "WEBP" : format == "jpeg" ? "\xff\xd8\xff" : "ftypavif");
    }
  }
}

TEST(HttpFormat, SheetsInEveryFormat) {
  RunningServer s;
  const std::pair<std::string, std::string> cases[] = {
      {"jpeg", "image/jpeg"}, {"avif", "image/avif"}, {"webp&webp_quality=70", "image/webp"}};
  for (const auto& [format, type] : cases) {
    auto res = s.client()->Post("/v1/swatches?size=32&ior=1.5,2&format=" + format, kTwoMaterials,
                                "model/gltf+json");
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << format << ": " << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), type);
    EXPECT_EQ(res->get_header_value("Swatch-Grid-Columns"), "2");
  }
}

TEST(HttpFormat, JpegWithATransparentBackgroundIs422NamingBoth) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?format=jpeg&background=transparent", kTwoMaterials,
                              "model/gltf+json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 422);
  const json p = json::parse(res->body);
  EXPECT_EQ(p["field"], "format");
  const std::string detail = p["detail"];
  EXPECT_NE(detail.find("format=jpeg"), std::string::npos) << detail;
  EXPECT_NE(detail.find("background=transparent"), std::string::npos) << detail;
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpFormat, JpegAndAvifQualityChangeTheBytesAndAreRanged) {
  RunningServer s;
  auto client = s.client();
  for (const std::string format : {"jpeg", "avif"}) {
    const std::string knob = format + "_quality";
    std::string bodies[2], tags[2];
    const char* qualities[] = {"20", "100"};
    for (int i = 0; i < 2; ++i) {
      auto res = client->Post("/v1/swatches?size=64&background=checker&format=" + format + "&" +
                                  knob + "=" + qualities[i],
                              kTwoMaterials, "model/gltf+json");
      ASSERT_TRUE(res);
      ASSERT_EQ(res->status, 200) << knob << ": " << res->body;
      EXPECT_EQ(res->get_header_value("Content-Type"), "image/" + format);
      bodies[i] = res->body;
      tags[i] = res->get_header_value("ETag");
    }
    EXPECT_NE(bodies[0], bodies[1]) << knob << " made no difference";
    EXPECT_LT(bodies[0].size(), bodies[1].size()) << knob << "=20 is not smaller than 100";
    EXPECT_NE(tags[0], tags[1]) << "the result cache mixed up " << knob;
    // The default is 90: not the bytes of either.
    auto plain = client->Post("/v1/swatches?size=64&background=checker&format=" + format,
                              kTwoMaterials, "model/gltf+json");
    ASSERT_TRUE(plain);
    ASSERT_EQ(plain->status, 200);
    EXPECT_NE(plain->body, bodies[0]);
    EXPECT_NE(plain->body, bodies[1]);
    // Out of range is 422, not a whole number 400 (as for every integer option).
    const std::pair<const char*, int> bad_values[] = {
        {"0", 422}, {"101", 422}, {"high", 400}, {"9.5", 400}};
    for (const auto& [bad, status] : bad_values) {
      auto res = client->Post("/v1/swatches?format=" + format + "&" + knob + "=" + bad,
                              kTwoMaterials, "model/gltf+json");
      ASSERT_TRUE(res);
      EXPECT_EQ(res->status, status) << knob << "=" << bad;
      EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
      const json p = json::parse(res->body, nullptr, false);
      EXPECT_EQ(p.value("field", ""), knob) << res->body;
    }
  }
}

}  // namespace
