// GET /metrics against a FakeRenderer: the text format, and the deltas that traffic leaves in it.
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "http_harness.hpp"
#include "observe_support.hpp"
#include "server/metrics.hpp"

namespace {

using swatchd::testkit::at;
using swatchd::testkit::eventually;
using swatchd::testkit::RunningServer;
using swatchd::testkit::scrape;
using swatchd::testkit::Series;

constexpr const char* kTwoMaterials =
    R"({"asset":{"version":"2.0"},"materials":[)"
    R"({"name":"red","pbrMetallicRoughness":{"baseColorFactor":[1,0,0,1]}},)"
    R"({"name":"blue","pbrMetallicRoughness":{"baseColorFactor":[0,0,1,1]}}]})";

swatchd::server::HttpConfig quiet() {
  swatchd::server::HttpConfig c;
  c.access_log = false;
  return c;
}

TEST(Metrics, ScrapeIsPrometheusTextWithEveryFamily) {
  RunningServer s(quiet());
  ASSERT_EQ(s.client()->Get("/healthz")->status, 200);  // a first request and its duration
  std::string body, type;
  ASSERT_TRUE(eventually([&] {
    auto res = s.client()->Get("/metrics");
    if (!res || res->status != 200) return false;
    body = res->body;
    type = res->get_header_value("Content-Type");
    return body.find("swatchd_http_requests_total{") != std::string::npos;
  }));
  EXPECT_EQ(type, swatchd::server::kMetricsContentType);
  for (const char* family :
       {"swatchd_http_requests_total counter", "swatchd_http_request_duration_seconds histogram",
        "swatchd_render_queue_wait_seconds histogram", "swatchd_render_seconds histogram",
        "swatchd_encode_seconds histogram", "swatchd_swatches_rendered_total counter",
        "swatchd_render_queue_depth gauge", "swatchd_renders_in_flight gauge",
        "swatchd_variant_compiles_total counter", "swatchd_variant_compile_seconds_total counter",
        "swatchd_environment_cache_hits_total counter",
        "swatchd_environment_cache_misses_total counter",
        "swatchd_http_received_bytes_total counter", "swatchd_http_sent_bytes_total counter",
        "process_resident_memory_bytes gauge"}) {
    EXPECT_NE(body.find(std::string("# TYPE ") + family + "\n"), std::string::npos)
        << family << " missing from\n"
        << body;
  }
  const Series m = swatchd::testkit::parse_scrape(body);
  for (const char* preset :
       {"draft", "preview", "balanced", "final", "reference"}) {  // 0 before any render
    const std::string key =
        std::string("swatchd_swatches_rendered_total{preset=\"") + preset + "\"}";
    EXPECT_EQ(m.count(key), 1u) << key;
  }
  EXPECT_GT(at(m, "process_resident_memory_bytes"), 1e6);  // this test process has megabytes
}

TEST(Metrics, CountsRequestsByRouteAndStatusAndTheirBytes) {
  RunningServer s(quiet());
  auto c = s.client();
  const Series before = scrape(*c);
  ASSERT_FALSE(before.empty());
  ASSERT_EQ(c->Get("/healthz")->status, 200);
  ASSERT_EQ(c->Get("/healthz")->status, 200);
  ASSERT_EQ(c->Get("/no/such/thing")->status, 404);
  auto png = c->Post("/v1/swatches?size=32", kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(png);
  ASSERT_EQ(png->status, 200) << png->body;
  ASSERT_EQ(c->Post("/v1/swatches?size=1", kTwoMaterials, "model/gltf+json")->status, 422);

  const std::string ok_swatches =
      R"(swatchd_http_requests_total{route="/v1/swatches",status="200"})";
  Series after;
  ASSERT_TRUE(eventually([&] {
    after = scrape(*c);
    return at(after, ok_swatches) - at(before, ok_swatches) >= 1 &&
           at(after, R"(swatchd_http_requests_total{route="/v1/swatches",status="422"})") >= 1;
  }));
  auto delta = [&](const std::string& k) { return at(after, k) - at(before, k); };
  EXPECT_EQ(delta(R"(swatchd_http_requests_total{route="/healthz",status="200"})"), 2);
  EXPECT_EQ(delta(R"(swatchd_http_requests_total{route="none",status="404"})"), 1);
  EXPECT_EQ(delta(ok_swatches), 1);
  EXPECT_EQ(delta(R"(swatchd_http_requests_total{route="/v1/swatches",status="422"})"), 1);
  // The scrape before counts itself once it is answered.
  EXPECT_GE(delta(R"(swatchd_http_requests_total{route="/metrics",status="200"})"), 1);
  EXPECT_EQ(delta(R"(swatchd_http_request_duration_seconds_count{route="/v1/swatches"})"), 2);
  EXPECT_EQ(delta(R"(swatchd_http_request_duration_seconds_count{route="/healthz"})"), 2);
  EXPECT_GT(delta(R"(swatchd_http_request_duration_seconds_sum{route="/v1/swatches"})"), 0);
  // Wire bytes: at least both bodies, and the PNG with its headers.
  EXPECT_GE(delta("swatchd_http_received_bytes_total"), 2.0 * std::string(kTwoMaterials).size());
  EXPECT_GT(delta("swatchd_http_sent_bytes_total"), static_cast<double>(png->body.size()));
}

TEST(Metrics, CountsSwatchesByPresetAndObservesEachStage) {
  RunningServer s(quiet());
  auto c = s.client();
  const Series before = scrape(*c);
  // 2 materials x 3 IORs under draft, 2 x 1 under the default (preview).
  ASSERT_EQ(
      c->Post("/v1/swatches?size=16&quality=draft&ior=1,1.5,2", kTwoMaterials, "model/gltf+json")
          ->status,
      200);
  ASSERT_EQ(c->Post("/v1/swatches?size=16", kTwoMaterials, "model/gltf+json")->status, 200);
  const std::string preview = R"(swatchd_swatches_rendered_total{preset="preview"})";
  Series after;
  ASSERT_TRUE(eventually([&] {
    after = scrape(*c);
    return at(after, preview) - at(before, preview) >= 2;
  }));
  auto delta = [&](const std::string& k) { return at(after, k) - at(before, k); };
  EXPECT_EQ(delta(R"(swatchd_swatches_rendered_total{preset="draft"})"), 6);
  EXPECT_EQ(delta(preview), 2);
  for (const char* h :
       {"swatchd_render_queue_wait_seconds", "swatchd_render_seconds", "swatchd_encode_seconds"}) {
    EXPECT_EQ(delta(std::string(h) + "_count"), 2) << h;
    EXPECT_EQ(delta(std::string(h) + R"(_bucket{le="+Inf"})"), 2) << h;
  }
  // The fake reports 0.25 ms of render and 0.05 ms of tone mapping per batch.
  EXPECT_NEAR(delta("swatchd_render_seconds_sum"), 2 * 0.0003, 1e-9);
  EXPECT_GT(delta("swatchd_encode_seconds_sum"), 0);
}

TEST(Metrics, CountsTheRendersOfAsyncJobs) {
  RunningServer s(quiet());
  auto c = s.client();
  const Series before = scrape(*c);
  // 2 materials x 3 IORs under draft, rendered by a job thread, not by a request's.
  auto submitted =
      c->Post("/v1/jobs?size=16&quality=draft&ior=1,1.5,2", kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  ASSERT_TRUE(eventually([&] {
    auto r = c->Get(location.c_str());
    return r && r->body.find("\"status\":\"done\"") != std::string::npos;
  }));
  const Series after = scrape(*c);
  auto delta = [&](const std::string& k) { return at(after, k) - at(before, k); };
  EXPECT_EQ(delta(R"(swatchd_swatches_rendered_total{preset="draft"})"), 6);
  for (const char* h :
       {"swatchd_render_queue_wait_seconds", "swatchd_render_seconds", "swatchd_encode_seconds"})
    EXPECT_EQ(delta(std::string(h) + "_count"), 1) << h;
  // The job renders in 6 parts (one per swatch, its progress), 0.3 ms each from the fake.
  EXPECT_NEAR(delta("swatchd_render_seconds_sum"), 6 * 0.0003, 1e-9);
  // The same request again is a result cache hit: nothing rendered, nothing counted.
  auto again =
      c->Post("/v1/jobs?size=16&quality=draft&ior=1,1.5,2", kTwoMaterials, "model/gltf+json");
  ASSERT_TRUE(again);
  ASSERT_EQ(again->status, 202);
  const std::string second = again->get_header_value("Location");
  ASSERT_TRUE(eventually([&] {
    auto r = c->Get(second.c_str());
    return r && r->body.find("\"status\":\"done\"") != std::string::npos;
  }));
  EXPECT_EQ(at(scrape(*c), R"(swatchd_swatches_rendered_total{preset="draft"})"),
            at(after, R"(swatchd_swatches_rendered_total{preset="draft"})"));
}

TEST(Metrics, GaugesShowTheRenderInFlightAndTheOneQueued) {
  swatchd::server::HttpConfig http = quiet();
  http.max_concurrent_renders = 1;
  RunningServer s(http);
  s.renderer().block();
  std::thread first(
      [&] { s.client()->Post("/v1/swatches?size=16", kTwoMaterials, "model/gltf+json"); });
  ASSERT_TRUE(s.renderer().wait_entered(1));
  std::thread second(
      [&] { s.client()->Post("/v1/swatches?size=16", kTwoMaterials, "model/gltf+json"); });
  auto c = s.client();
  Series during;
  const bool seen = eventually([&] {
    during = scrape(*c);
    return at(during, "swatchd_render_queue_depth") == 1;
  });
  EXPECT_TRUE(seen);
  EXPECT_EQ(at(during, "swatchd_renders_in_flight"), 1);
  s.renderer().unblock();
  first.join();
  second.join();
  const Series idle = scrape(*c);
  EXPECT_EQ(at(idle, "swatchd_render_queue_depth"), 0);
  EXPECT_EQ(at(idle, "swatchd_renders_in_flight"), 0);
}

}  // namespace
