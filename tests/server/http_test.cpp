// HttpServer against a FakeRenderer: routes, uploads, problem+json, busy, readiness.
#include <atomic>
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"
#include "server/problem.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

namespace fx = swatchd::test;
using nlohmann::json;
using swatchd::testkit::RunningServer;

constexpr const char* kRedGltf =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}}]})";

// Every part of an Upload as multipart/form-data: "gltf" plus one part per resource, whose
// filename is the resource's relative uri.
httplib::MultipartFormDataItems multipart_items(const swatchd::api::Upload& upload) {
  httplib::MultipartFormDataItems items = {
      {"gltf", upload.document, "scene.gltf", "model/gltf+json"}};
  int i = 0;
  for (const auto& [uri, bytes] : upload.resources) {
    items.push_back({"resource" + std::to_string(i++), bytes, uri, "application/octet-stream"});
  }
  return items;
}

void expect_png_swatch(const httplib::Result& res) {
  ASSERT_TRUE(res) << httplib::to_string(res.error());
  EXPECT_EQ(res->status, 200) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(res->body.rfind("\x89PNG\r\n\x1a\n", 0), 0u) << "body is not a PNG";
  const std::string timing = res->get_header_value("Server-Timing");
  EXPECT_NE(timing.find("parse"), std::string::npos) << timing;
  EXPECT_NE(timing.find("render"), std::string::npos) << timing;
  EXPECT_NE(timing.find("encode"), std::string::npos) << timing;
  EXPECT_EQ(res->get_header_value("Cache-Control"), "private, no-cache");  // result_cache_http
}

// Status, problem+json content type and the members every problem has; returns the body.
json expect_problem(const httplib::Result& res, int status, const std::string& code) {
  EXPECT_TRUE(res) << httplib::to_string(res.error());
  if (!res) return {};
  EXPECT_EQ(res->status, status) << res->body;
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
  json body = json::parse(res->body, nullptr, false);
  EXPECT_FALSE(body.is_discarded()) << res->body;
  if (body.is_discarded()) return {};
  EXPECT_EQ(body.value("status", 0), status);
  EXPECT_EQ(body.value("code", ""), code);
  EXPECT_FALSE(body.value("detail", "").empty());
  EXPECT_FALSE(body.value("title", "").empty());
  EXPECT_FALSE(body.value("type", "").empty());
  return body;
}

// ---- uploads that succeed ---------------------------------------------------------------------

TEST(HttpSwatch, GlbUploadRendersPng) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("red").base_color(1, 0, 0, 1);
  auto res = s.client()->Post("/v1/swatches?size=64", b.glb(), "model/gltf-binary");
  expect_png_swatch(res);
  EXPECT_EQ(s.renderer().completed(), 1);
}

TEST(HttpSwatch, GlbWithEmbeddedTextureRendersPng) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("tex").base_color_texture(b.texture(b.image_embedded(fx::make_png(2, 2))));
  expect_png_swatch(s.client()->Post("/v1/swatches?size=64", b.glb(), "model/gltf-binary"));
}

TEST(HttpSwatch, GltfJsonWithDataUriImageRendersPng) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("tex").base_color_texture(b.texture(b.image_data_uri(fx::make_png(2, 2))));
  b.material("blue").base_color(0, 0, 1, 1);
  auto res = s.client()->Post("/v1/swatches?size=64", b.gltf_json(), "model/gltf+json");
  expect_png_swatch(res);
}

TEST(HttpSwatch, MediaTypeParametersAndCaseAreIgnored) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?size=64", kRedGltf, "Model/glTF+JSON; charset=utf-8");
  expect_png_swatch(res);
}

TEST(HttpSwatch, MultipartUploadWithResourcePartRendersPng) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("tex").base_color_texture(
      b.texture(b.image_external("textures/a.png", fx::make_png(2, 2))));
  auto upload = b.upload_gltf();
  ASSERT_EQ(upload.resources.count("textures/a.png"), 1u);
  auto res = s.client()->Post("/v1/swatches?size=64", multipart_items(upload));
  expect_png_swatch(res);
}

TEST(HttpSwatch, MultipartGlbPartIsSniffedAsGlb) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("red").base_color(1, 0, 0, 1);
  httplib::MultipartFormDataItems items = {
      {"gltf", b.glb(), "scene.glb", "application/octet-stream"},
  };
  expect_png_swatch(s.client()->Post("/v1/swatches?size=64", items));
}

TEST(HttpSwatch, MultipartWithoutTheResourceIsAProblemNotACrash) {
  RunningServer s;
  fx::GltfBuilder b;
  b.material("tex").base_color_texture(b.texture(b.image_external("textures/a.png", std::nullopt)));
  auto res = s.client()->Post("/v1/swatches?size=64", multipart_items(b.upload_gltf()));
  ASSERT_TRUE(res);
  if (res->status != 200) {
    EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json") << res->body;
    EXPECT_LT(res->status, 500) << res->body;
  }
}

TEST(HttpSwatch, SwatchResponseIsNoSniff) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("X-Content-Type-Options"), "nosniff");
}

// ---- errors ----------------------------------------------------------------------------------

TEST(HttpSwatch, WrongMediaTypeIs415NamingTheAcceptedTypes) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches", kRedGltf, "application/json");
  json p = expect_problem(res, 415, "unsupported_media_type");
  const std::string detail = p.value("detail", "");
  EXPECT_NE(detail.find("Content-Type"), std::string::npos) << detail;
  EXPECT_NE(detail.find("model/gltf-binary"), std::string::npos) << detail;
  EXPECT_NE(detail.find("model/gltf+json"), std::string::npos) << detail;
  EXPECT_NE(detail.find("multipart/form-data"), std::string::npos) << detail;
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpSwatch, InvalidIorIs422ProblemNamingIor) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?ior=0.5", kRedGltf, "model/gltf+json");
  json p = expect_problem(res, 422, "invalid_option");
  EXPECT_NE(p.value("detail", "").find("ior"), std::string::npos) << p.dump();
  EXPECT_EQ(p.value("field", ""), "ior");
  EXPECT_EQ(p.value("type", ""), "https://swatchd.dev/problems/invalid_option");
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpSwatch, UnknownQueryParameterReachesTheServiceAndIsRefused) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?iorr=1.5", kRedGltf, "model/gltf+json");
  ASSERT_TRUE(res);
  EXPECT_GE(res->status, 400);
  EXPECT_LT(res->status, 500);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
}

TEST(HttpSwatch, BrokenPercentEscapeInQueryIs400MalformedOption) {
  RunningServer s;
  auto res = s.client()->Post("/v1/swatches?ior=1%zz", kRedGltf, "model/gltf+json");
  json p = expect_problem(res, 400, "malformed_option");
  EXPECT_EQ(p.value("field", ""), "ior");
}

TEST(HttpSwatch, RendererErrorBecomesItsProblem) {
  RunningServer s;
  s.renderer().fail_with(
      swatchd::api::make_error(swatchd::api::ErrorCode::RenderFailed, "device lost"));
  auto res = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json");
  expect_problem(res, 500, "render_failed");
}

TEST(HttpSwatch, MultipartWithoutGltfPartIs400) {
  RunningServer s;
  httplib::MultipartFormDataItems items = {{"texture", fx::make_png(1, 1), "tex.png", "image/png"}};
  json p = expect_problem(s.client()->Post("/v1/swatches", items), 400, "malformed_upload");
  EXPECT_EQ(p.value("field", ""), "gltf");
}

TEST(HttpSwatch, MultipartResourceWithoutFilenameIs400) {
  RunningServer s;
  httplib::MultipartFormDataItems items = {{"gltf", kRedGltf, "a.gltf", "model/gltf+json"},
                                           {"texture", fx::make_png(1, 1), "", "image/png"}};
  json p = expect_problem(s.client()->Post("/v1/swatches", items), 400, "malformed_upload");
  EXPECT_EQ(p.value("field", ""), "texture");
}

TEST(HttpSwatch, MultipartPartCountOverLimitIs422) {
  swatchd::server::ServiceConfig config;
  config.limits.max_multipart_parts = 2;
  RunningServer s({}, config);
  httplib::MultipartFormDataItems items = {{"gltf", kRedGltf, "a.gltf", "model/gltf+json"},
                                           {"r1", "x", "1.bin", "application/octet-stream"},
                                           {"r2", "y", "2.bin", "application/octet-stream"}};
  json p = expect_problem(s.client()->Post("/v1/swatches", items), 422, "limit_exceeded");
  EXPECT_NE(p.value("detail", "").find("SWATCHD_MAX_PARTS"), std::string::npos);
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpSwatch, MultipartEnvironmentOverLimitIs422) {
  swatchd::server::ServiceConfig config;
  config.limits.max_environment_bytes = 16;
  RunningServer s({}, config);
  httplib::MultipartFormDataItems items = {
      {"gltf", kRedGltf, "a.gltf", "model/gltf+json"},
      {"environment", std::string(64, 'x'), "sky.hdr", "image/vnd.radiance"}};
  json p = expect_problem(s.client()->Post("/v1/swatches", items), 422, "limit_exceeded");
  EXPECT_EQ(p.value("field", ""), "environment");
}

TEST(HttpSwatch, BodyOverLimitWithContentLengthIs413NamingTheLimit) {
  swatchd::server::ServiceConfig config;
  config.limits.max_body_bytes = 1000;
  RunningServer s({}, config);
  auto res = s.client()->Post("/v1/swatches", std::string(4000, ' '), "model/gltf+json");
  json p = expect_problem(res, 413, "payload_too_large");
  EXPECT_NE(p.value("detail", "").find("1000"), std::string::npos) << p.dump();
}

// ---- routes ----------------------------------------------------------------------------------

TEST(HttpRoutes, UnknownRouteIs404Problem) {
  RunningServer s;
  expect_problem(s.client()->Get("/v2/nothing"), 404, "not_found");
}

TEST(HttpRoutes, WrongMethodIs405ProblemWithAllow) {
  RunningServer s;
  auto res = s.client()->Get("/v1/swatches");
  expect_problem(res, 405, "method_not_allowed");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->get_header_value("Allow"), "POST");
  auto res2 = s.client()->Post("/healthz", "", "text/plain");
  expect_problem(res2, 405, "method_not_allowed");
  ASSERT_TRUE(res2);
  EXPECT_EQ(res2->get_header_value("Allow"), "GET, HEAD");
}

TEST(HttpRoutes, HealthzIsOk) {
  RunningServer s;
  auto res = s.client()->Get("/healthz");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(json::parse(res->body), json({{"status", "ok"}}));
}

TEST(HttpRoutes, InfoIsServiceInfoAsJson) {
  RunningServer s;
  auto res = s.client()->Get("/v1/info");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json");
  json body = json::parse(res->body, nullptr, false);
  ASSERT_FALSE(body.is_discarded());
  EXPECT_EQ(body, s.service().info());
}

TEST(HttpReadiness, ReadyzFollowsSetReady) {
  RunningServer s;
  auto ok = s.client()->Get("/readyz");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  s.http().set_ready(false);
  auto res = s.client()->Get("/readyz");
  expect_problem(res, 503, "not_ready");
  // Not ready: renders are refused too, healthz still answers.
  expect_problem(s.client()->Post("/v1/swatches", kRedGltf, "model/gltf+json"), 503, "not_ready");
  auto health = s.client()->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  s.http().set_ready(true);
  auto again = s.client()->Get("/readyz");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 200);
}

TEST(HttpReadiness, StopTurnsReadyzTo503BeforeTheListenerCloses) {
  swatchd::server::HttpConfig config;
  config.stop_grace = std::chrono::milliseconds(1500);
  RunningServer s(config);
  std::thread stopper([&] { s.http().stop(); });
  while (s.http().ready()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  auto res = s.client()->Get("/readyz");
  expect_problem(res, 503, "not_ready");
  stopper.join();
  EXPECT_FALSE(s.client()->Get("/healthz")) << "listener still open after stop()";
}

// ---- bounded concurrency ---------------------------------------------------------------------

TEST(HttpBusy, FullQueueIs503BusyWithRetryAfter) {
  swatchd::server::HttpConfig config;
  config.max_concurrent_renders = 1;
  config.max_queued = 0;
  RunningServer s(config);
  s.renderer().block();
  httplib::Result first{nullptr, httplib::Error::Unknown};
  std::thread holder(
      [&] { first = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json"); });
  EXPECT_TRUE(s.renderer().wait_entered(1));
  auto res = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json");
  expect_problem(res, 503, "busy");
  if (res) {
    EXPECT_EQ(res->get_header_value("Retry-After"), "1");
  }
  s.renderer().unblock();
  holder.join();
  expect_png_swatch(first);
}

TEST(HttpBusy, QueuedRenderRunsOnceTheSlotFrees) {
  swatchd::server::HttpConfig config;
  config.max_concurrent_renders = 1;
  config.max_queued = 1;
  RunningServer s(config);
  s.renderer().block();
  httplib::Result first{nullptr, httplib::Error::Unknown}, second{nullptr, httplib::Error::Unknown};
  std::thread a(
      [&] { first = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json"); });
  EXPECT_TRUE(s.renderer().wait_entered(1));
  std::thread b(
      [&] { second = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json"); });
  for (int i = 0; i < 5000 && s.http().render_load().waiting < 1; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_EQ(s.http().render_load().waiting, 1);
  // The queue (1) is full now: a third request is turned away at once.
  auto third = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json");
  expect_problem(third, 503, "busy");
  s.renderer().unblock();
  a.join();
  b.join();
  expect_png_swatch(first);
  expect_png_swatch(second);
  EXPECT_EQ(s.renderer().completed(), 2);
}

TEST(HttpErrors, ExceptionIs500ProblemWithoutExceptionText) {
  RunningServer s;
  s.renderer().throw_on_render("secret-path /etc/shadow");
  auto res = s.client()->Post("/v1/swatches?size=64", kRedGltf, "model/gltf+json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 500);
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_FALSE(res->has_header("EXCEPTION_WHAT"));
  EXPECT_EQ(res->body.find("secret"), std::string::npos) << res->body;
  for (const auto& [k, v] : res->headers) EXPECT_EQ(v.find("secret"), std::string::npos) << k;
}

}  // namespace
