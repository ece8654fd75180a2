// The access log: one JSON line per answered request, with the id, the route, the status, the
// wire bytes, the time by stage and what a render counted.
#include <algorithm>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"
#include "observe_support.hpp"
#include "server/access_log.hpp"
#include "tests/support/gltf_fixtures.hpp"

namespace {

using nlohmann::json;
using swatchd::testkit::eventually;
using swatchd::testkit::LineSink;
using swatchd::testkit::raw_request;
using swatchd::testkit::RunningServer;

swatchd::server::HttpConfig logging_to(LineSink& sink) {
  swatchd::server::HttpConfig c;
  c.access_log_sink = sink.sink();
  return c;
}

// The one line whose id is `id`, parsed; waits for it (lines are written after the answer).
json line_with_id(const LineSink& sink, const std::string& id) {
  json found;
  eventually([&] {
    for (const std::string& line : sink.lines()) {
      const json j = json::parse(line, nullptr, false);
      if (j.is_object() && j.value("id", "") == id) {
        found = j;
        return true;
      }
    }
    return false;
  });
  return found;
}

TEST(AccessLog, ARenderIsOneLineWithStagesSwatchesPresetAndWarnings) {
  LineSink sink;
  RunningServer s(logging_to(sink));
  swatchd::test::GltfBuilder b;
  b.material("textured").base_color_texture(b.texture(b.image_external("gone.png", std::nullopt)));
  b.material("plain");
  const std::string body = b.gltf_json();
  auto res = s.client()->Post("/v1/swatches?size=16&quality=draft&ior=1,1.5",
                              {{"X-Request-Id", "log-1"}}, body, "model/gltf+json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json j = line_with_id(sink, "log-1");
  ASSERT_TRUE(j.is_object()) << "no line with id log-1";
  EXPECT_EQ(j.value("method", ""), "POST");
  EXPECT_EQ(j.value("route", ""), "/v1/swatches");
  EXPECT_EQ(j.value("status", 0), 200);
  EXPECT_GT(j.value("bytes_in", 0u), body.size());        // the body and the head
  EXPECT_GT(j.value("bytes_out", 0u), res->body.size());  // the PNG and the head
  EXPECT_EQ(j.value("swatches", 0), 4);
  EXPECT_EQ(j.value("preset", ""), "draft");
  const auto& w = j["warnings"];
  EXPECT_NE(std::find(w.begin(), w.end(), "texture_missing"), w.end()) << j.dump();
  for (const char* stage : {"total", "queue", "parse", "render", "tonemap", "encode"}) {
    ASSERT_TRUE(j["ms"].contains(stage)) << stage << " in " << j.dump();
    EXPECT_GE(j["ms"][stage].get<double>(), 0.0) << stage;
  }
  EXPECT_NEAR(j["ms"]["render"].get<double>(), 0.25, 1e-9);  // what the fake reports
  EXPECT_GE(j["ms"]["total"].get<double>(), j["ms"]["encode"].get<double>());
  const std::string time = j.value("time", "");
  EXPECT_EQ(time.size(), 24u) << time;  // 2026-12-16T19:38:24.123Z
  EXPECT_EQ(time.back(), 'Z') << time;
}

TEST(AccessLog, RefusalsAreLoggedWithoutRenderFields) {
  LineSink sink;
  RunningServer s(logging_to(sink));
  auto res = s.client()->Get("/no/such/path", {{"X-Request-Id", "log-404"}});
  ASSERT_EQ(res->status, 404);
  const json j = line_with_id(sink, "log-404");
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j.value("route", ""), "none");  // never the path the client sent
  EXPECT_EQ(j.value("status", 0), 404);
  EXPECT_FALSE(j.contains("swatches"));
  EXPECT_FALSE(j.contains("preset"));
  EXPECT_TRUE(j["ms"].contains("total"));
  EXPECT_FALSE(j["ms"].contains("render"));
}

TEST(AccessLog, EveryLineIsOneLineOfJsonWhateverTheRequestHeld) {
  LineSink sink;
  RunningServer s(logging_to(sink));
  raw_request(s.port(), "GET /a%0d%0ab\"x\" HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
  raw_request(s.port(), "BREW /\r\n\r\n");  // no version: httplib's own 400
  raw_request(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Request-Id: \"}\n{\r\n\r\n");
  ASSERT_TRUE(eventually([&] { return sink.lines().size() >= 3; }));
  for (const std::string& line : sink.lines()) {
    ASSERT_FALSE(line.empty());
    EXPECT_EQ(line.back(), '\n');
    EXPECT_EQ(line.find('\n'), line.size() - 1) << line;
    EXPECT_EQ(line.find('\r'), std::string::npos) << line;
    EXPECT_TRUE(json::parse(line, nullptr, false).is_object()) << line;
  }
}

TEST(AccessLog, AConnectionWithoutARequestWritesNoLine) {
  LineSink sink;
  RunningServer s(logging_to(sink));
  const int fd = swatchd::testkit::connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  ::close(fd);
  ASSERT_EQ(s.client()->Get("/healthz", {{"X-Request-Id", "after"}})->status, 200);
  ASSERT_TRUE(line_with_id(sink, "after").is_object());
  EXPECT_EQ(sink.lines().size(), 1u);
}

TEST(AccessLog, OffWritesNothing) {
  LineSink sink;
  swatchd::server::HttpConfig http = logging_to(sink);
  http.access_log = false;
  RunningServer s(http);
  ASSERT_EQ(s.client()->Get("/healthz")->status, 200);
  ASSERT_EQ(s.client()->Get("/nowhere")->status, 404);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(sink.lines().empty());
}

TEST(AccessLog, TheLineOfARecordNamesEveryField) {
  swatchd::server::RequestRecord r;
  r.time = std::chrono::system_clock::time_point(std::chrono::milliseconds(1781638704123));
  r.id = "i";
  r.method = "POST";
  r.route = "/v1/swatches";
  r.status = 200;
  r.bytes_in = 10;
  r.bytes_out = 20;
  r.total_ms = 12.346;
  r.rendered = true;
  r.timings.queue_ms = 1;
  r.timings.render_ms = 2.5;
  r.stats.swatches = 3;
  r.stats.preset = "final";
  r.warnings = {"a", "b"};
  const json j = json::parse(swatchd::server::access_log_line(r));
  EXPECT_EQ(j.value("time", ""), "2026-06-16T19:38:24.123Z");
  EXPECT_EQ(j["ms"]["total"].get<double>(), 12.35);
  EXPECT_EQ(j["ms"]["queue"].get<double>(), 1);
  EXPECT_EQ(j["ms"]["render"].get<double>(), 2.5);
  EXPECT_EQ(j.value("bytes_in", 0), 10);
  EXPECT_EQ(j.value("bytes_out", 0), 20);
  EXPECT_EQ(j.value("swatches", 0), 3);
  EXPECT_EQ(j.value("preset", ""), "final");
  EXPECT_EQ(j["warnings"], json::array({"a", "b"}));
}

}  // namespace
