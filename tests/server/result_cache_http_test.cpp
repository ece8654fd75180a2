// The result cache over HTTP, against a FakeRenderer that counts renders: ETag, If-None-Match,
// hits without a render, misses on any change, errors never cached; and, with the real renderer,
// a repeat that is byte-identical and at least 10x faster.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "e2e_support.hpp"
#include "http_harness.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

namespace fx = swatchd::test;
using swatchd::testkit::RunningServer;

constexpr const char* kRed =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}}]})";

httplib::Result post(RunningServer& s, const std::string& query, const std::string& body = kRed,
                     const httplib::Headers& headers = {}) {
  return s.client()->Post(("/v1/swatches?" + query).c_str(), headers, body, "model/gltf+json");
}

TEST(ResultCacheHttp, RepeatIsAHitWithTheSameBytesAndNoRender) {
  RunningServer s;
  auto first = post(s, "size=32");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 200) << first->body;
  EXPECT_EQ(first->get_header_value("Swatch-Cache"), "miss");
  const std::string etag = first->get_header_value("ETag");
  EXPECT_EQ(etag.size(), 66u) << etag;  // a strong tag: "<64 hex digits>"
  EXPECT_EQ(etag.front(), '"');
  EXPECT_EQ(first->get_header_value("Cache-Control"), "private, no-cache");
  auto second = post(s, "size=32");
  ASSERT_TRUE(second);
  EXPECT_EQ(second->status, 200);
  EXPECT_EQ(second->get_header_value("Swatch-Cache"), "hit");
  EXPECT_EQ(second->body, first->body);
  EXPECT_EQ(second->get_header_value("ETag"), etag);
  EXPECT_EQ(second->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(second->get_header_value("Swatch-Grid-Rows"),
            first->get_header_value("Swatch-Grid-Rows"));
  EXPECT_EQ(s.renderer().entered(), 1);
  const auto stats = s.http().result_cache_stats();
  EXPECT_EQ(stats.hits, 1u);
  EXPECT_EQ(stats.misses, 1u);
}

TEST(ResultCacheHttp, IfNoneMatchAnswers304WithoutRendering) {
  RunningServer s;
  auto first = post(s, "size=32");
  ASSERT_TRUE(first);
  const std::string etag = first->get_header_value("ETag");
  RunningServer fresh;  // nothing cached there: the tag alone names the answer
  auto res = post(fresh, "size=32", kRed, {{"If-None-Match", "\"other\", W/" + etag}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 304);
  EXPECT_TRUE(res->body.empty());
  EXPECT_EQ(res->get_header_value("ETag"), etag);
  EXPECT_EQ(fresh.renderer().entered(), 0);
  auto other = post(fresh, "size=32", kRed, {{"If-None-Match", "\"not-it\""}});
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
  EXPECT_EQ(fresh.renderer().entered(), 1);
}

TEST(ResultCacheHttp, AnyOptionOrUploadedByteChangeMisses) {
  RunningServer s;
  ASSERT_EQ(post(s, "size=32")->status, 200);
  ASSERT_EQ(post(s, "size=33")->get_header_value("Swatch-Cache"), "miss");
  ASSERT_EQ(post(s, "size=32&ior=1.5")->get_header_value("Swatch-Cache"), "miss");
  std::string body = kRed;
  body.replace(body.find("[1,0,0,1]"), 9, "[1,0,0,0.5]");
  ASSERT_EQ(post(s, "size=32", body)->get_header_value("Swatch-Cache"), "miss");
  EXPECT_EQ(s.renderer().entered(), 4);
  EXPECT_EQ(post(s, "ior=material&size=32")->get_header_value("Swatch-Cache"), "hit");
}

TEST(ResultCacheHttp, MultipartPartBytesAreInTheKey) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("tex").base_color_texture(
      b.texture(b.image_external("a.png", fx::make_png(2, 2, 255, 0, 0))));
  auto upload = b.upload_gltf();
  auto items = [&](const std::string& png) {
    return httplib::MultipartFormDataItems{{"gltf", upload.document, "scene.gltf", ""},
                                           {"r", png, "a.png", "image/png"}};
  };
  auto a = s.client()->Post("/v1/swatches?size=16", items(fx::make_png(2, 2, 255, 0, 0)));
  auto b2 = s.client()->Post("/v1/swatches?size=16", items(fx::make_png(2, 2, 0, 255, 0)));
  ASSERT_TRUE(a && b2);
  EXPECT_EQ(a->status, 200) << a->body;
  EXPECT_EQ(b2->get_header_value("Swatch-Cache"), "miss");
  EXPECT_NE(a->get_header_value("ETag"), b2->get_header_value("ETag"));
}

TEST(ResultCacheHttp, ProblemsAreNeverCached) {
  RunningServer s;
  s.renderer().fail_with(swatchd::api::make_error(swatchd::api::ErrorCode::Internal, "boom"));
  for (int i = 0; i < 2; ++i) {
    auto res = post(s, "size=32");
    ASSERT_TRUE(res);
    EXPECT_EQ(res->status, 500);
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-store");
  }
  EXPECT_EQ(s.renderer().entered(), 2);
  auto bad = post(s, "size=3");  // options that do not parse: no key, no tag
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 422);
  EXPECT_FALSE(bad->has_header("ETag"));
}

TEST(ResultCacheHttp, ZeroBytesKeepsNothingButStillTagsAnswers) {
  swatchd::server::ServiceConfig service;
  service.limits.result_cache_bytes = 0;
  RunningServer s({}, service);
  auto first = post(s, "size=32");
  auto second = post(s, "size=32");
  ASSERT_TRUE(first && second);
  EXPECT_EQ(second->get_header_value("Swatch-Cache"), "miss");
  EXPECT_EQ(second->get_header_value("ETag"), first->get_header_value("ETag"));
  EXPECT_EQ(s.renderer().entered(), 2);
}

// ---- the real renderer
// ---------------------------------------------------------------------------

TEST(ResultCacheRealRenderer, RepeatIsByteIdenticalAndAtLeastTenTimesFaster) {
  for (const char* format : {"png", "exr"}) {
    swatchd::server::ServiceConfig no_cache;
    no_cache.limits.result_cache_bytes = 0;
    swatchd::e2e::RealServer uncached({}, no_cache), cached;
    // Eight 256² swatches: a render of tens of milliseconds even with the environment table and
    // the material in a texel buffer (about 6 ms per swatch on one lavapipe thread), so that the
    // ratio measures the cache and not the machine's noise.
    const std::string q =
        std::string("/v1/swatches?size=256&ior=1.0,1.25,1.5,1.75,2.0,2.25,2.5,3.0&format=") +
        format;
    // Two renders without the cache: a deterministic renderer gives the same bytes (for EXR this
    // needs image_io's fixed DateTime).
    auto r1 = uncached.client()->Post(q.c_str(), kRed, "model/gltf+json");
    auto r2 = uncached.client()->Post(q.c_str(), kRed, "model/gltf+json");
    ASSERT_TRUE(r1 && r2);
    ASSERT_EQ(r1->status, 200) << r1->body;
    EXPECT_EQ(r1->body, r2->body) << format << ": two renders of one request differ";

    const auto timed = [&](swatchd::e2e::RealServer& s, std::string& body) {
      const auto t0 = std::chrono::steady_clock::now();
      auto r = s.client()->Post(q.c_str(), kRed, "model/gltf+json");
      const double ms =
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      EXPECT_TRUE(r && r->status == 200);
      if (r) body = r->body;
      return ms;
    };
    std::string miss_body, hit_body;
    const double miss_ms = timed(cached, miss_body);
    double hit_ms = timed(cached, hit_body);  // the fastest of three hits: one may meet a stall
    for (int i = 0; i < 2; ++i) hit_ms = std::min(hit_ms, timed(cached, hit_body));
    EXPECT_EQ(hit_body, miss_body) << format;
    EXPECT_EQ(hit_body, r1->body) << format;
    EXPECT_GE(miss_ms, 10 * hit_ms) << format << ": miss " << miss_ms << " ms, hit " << hit_ms;
    std::printf("[ result cache ] %s: miss %.1f ms, hit %.2f ms (%.0fx)\n", format, miss_ms, hit_ms,
                miss_ms / hit_ms);
  }
}

}  // namespace
