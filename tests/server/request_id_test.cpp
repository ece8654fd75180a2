// X-Request-Id: kept when sane, made otherwise, echoed on every answer and in every problem+json.
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"
#include "server/request_id.hpp"

namespace {

using nlohmann::json;
using swatchd::server::is_sane_request_id;
using swatchd::testkit::raw_request;
using swatchd::testkit::RunningServer;

swatchd::server::HttpConfig quiet() {
  swatchd::server::HttpConfig c;
  c.access_log = false;
  return c;
}

bool is_generated(const std::string& id) {
  return id.size() == 32 && id.find_first_not_of("0123456789abcdef") == std::string::npos;
}

TEST(RequestId, SaneIdsAreBoundedInLengthAndCharset) {
  EXPECT_TRUE(is_sane_request_id("abc-123"));
  EXPECT_TRUE(is_sane_request_id("trace:4bf92f35/span=00f0@x.y_z+1"));
  EXPECT_TRUE(is_sane_request_id(std::string(64, 'a')));
  EXPECT_FALSE(is_sane_request_id(""));
  EXPECT_FALSE(is_sane_request_id(std::string(65, 'a')));
  for (const char* bad : {"a b", "a\rb", "a\nb", "a\"b", "a\\b", "a,b", "a;b", "a<b", "\x7f",
                          "caf\xc3\xa9", "a\tb"}) {
    EXPECT_FALSE(is_sane_request_id(bad)) << bad;
  }
}

TEST(RequestId, NewIdsAre128BitHexAndDistinct) {
  std::set<std::string> ids;
  for (int i = 0; i < 1000; ++i) {
    const std::string id = swatchd::server::new_request_id();
    EXPECT_TRUE(is_generated(id)) << id;
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 1000u);
}

TEST(RequestId, ASaneClientIdIsEchoedOnSuccessAndOnProblems) {
  RunningServer s(quiet());
  auto c = s.client();
  for (const char* path : {"/healthz", "/v1/info", "/metrics", "/", "/nowhere"}) {
    auto res = c->Get(path, {{"X-Request-Id", "client-7"}});
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->get_header_value("X-Request-Id"), "client-7") << path;
  }
  auto problem = c->Get("/nowhere", {{"X-Request-Id", "client-8"}});
  ASSERT_EQ(problem->status, 404);
  EXPECT_EQ(json::parse(problem->body).value("request_id", ""), "client-8") << problem->body;
}

TEST(RequestId, AnInsaneOrMissingIdIsReplacedByANewOne) {
  RunningServer s(quiet());
  auto c = s.client();
  std::set<std::string> seen;
  for (const std::string& sent :
       {std::string(), std::string(65, 'x'), std::string("a b"), std::string("<script>")}) {
    httplib::Headers h;
    if (!sent.empty()) h.emplace("X-Request-Id", sent);
    auto res = c->Get("/healthz", h);
    ASSERT_TRUE(res);
    const std::string id = res->get_header_value("X-Request-Id");
    EXPECT_TRUE(is_generated(id)) << "sent '" << sent << "', got '" << id << "'";
    seen.insert(id);
  }
  EXPECT_EQ(seen.size(), 4u);
}

TEST(RequestId, TwoIdHeadersAreReplacedByANewOne) {
  RunningServer s(quiet());
  auto r = raw_request(s.port(),
                       "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Request-Id: one\r\n"
                       "X-Request-Id: two\r\nConnection: close\r\n\r\n");
  ASSERT_TRUE(r.ok) << r.head;
  EXPECT_TRUE(is_generated(r.header("X-Request-Id").value_or(""))) << r.head;
}

TEST(RequestId, ACarriageReturnInTheIdIsNeverEchoed) {
  RunningServer s(quiet());
  auto r = raw_request(s.port(),
                       "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Request-Id: abc\rInjected: 1\r\n"
                       "Connection: close\r\n\r\n");
  ASSERT_TRUE(r.ok) << r.head;
  EXPECT_EQ(r.head.find("Injected"), std::string::npos) << r.head;
  for (const auto& [name, value] : r.headers) {
    EXPECT_EQ(value.find('\r'), std::string::npos) << name;
  }
}

// httplib percent-decodes header values (docs/threats.md, T11): the decoded id is what is checked.
TEST(RequestId, APercentEncodedCrlfInTheIdIsNeverEchoed) {
  RunningServer s(quiet());
  auto r =
      raw_request(s.port(),
                  "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Request-Id: abc%0D%0AInjected:%201\r\n"
                  "Connection: close\r\n\r\n");
  ASSERT_TRUE(r.ok) << r.head;
  EXPECT_EQ(r.head.find("Injected"), std::string::npos) << r.head;
  EXPECT_TRUE(is_generated(r.header("X-Request-Id").value_or(""))) << r.head;
}

// Every kind of refusal, httplib's own included: the body names the id of the header, and its
// Content-Length still matches it.
TEST(RequestId, EveryProblemCarriesTheIdAndAMatchingLength) {
  RunningServer s(quiet());
  const std::string id = "X-Request-Id: p-1\r\n";
  const std::string end = "Connection: close\r\n\r\n";
  const std::string requests[] = {
      "GET /nowhere HTTP/1.1\r\nHost: x\r\n" + id + end,                      // 404
      "DELETE /healthz HTTP/1.1\r\nHost: x\r\n" + id + end,                   // 405
      "POST /v1/swatches HTTP/1.1\r\nHost: x\r\n" + id + end,                 // 411
      "GET /healthz HTTP/1.1\r\nHost: x\r\nRange: bytes=0-1\r\n" + id + end,  // 416
      "POST /v1/swatches?size=1 HTTP/1.1\r\nHost: x\r\nContent-Type: model/gltf+json\r\n"
      "Content-Length: 2\r\n" +
          id + end + "{}",                                                       // 422
      "GET /" + std::string(9000, 'a') + " HTTP/1.1\r\nHost: x\r\n" + id + end,  // 414
  };
  for (const std::string& req : requests) {
    auto r = raw_request(s.port(), req);
    ASSERT_TRUE(r.ok) << req.substr(0, 60);
    EXPECT_GE(r.status, 400) << r.head;
    EXPECT_EQ(r.header("Content-Type").value_or(""), "application/problem+json") << r.head;
    const json body = json::parse(r.body, nullptr, false);
    ASSERT_TRUE(body.is_object()) << r.status << " " << r.body;
    EXPECT_FALSE(body.value("request_id", "").empty()) << r.status << " " << r.body;
    EXPECT_EQ(body.value("request_id", ""), r.header("X-Request-Id").value_or("?")) << r.head;
    EXPECT_EQ(r.header("Content-Length").value_or(""), std::to_string(r.body.size())) << r.head;
  }
}

}  // namespace
