// server/guards and the route table, on hand-built requests (no socket): what is refused before
// routing, with which status and code. The same refusals over raw sockets: http_guard_test.cpp.
#include <string>
#include <utility>
#include <vector>

#include <httplib.h>

#include <gtest/gtest.h>

#include "server/guards.hpp"
#include "server/routes.hpp"

namespace {

using namespace swatchd;

httplib::Request request(std::string method, std::string path,
                         std::vector<std::pair<std::string, std::string>> headers = {}) {
  httplib::Request r;
  r.method = std::move(method);
  r.path = std::move(path);
  for (auto& [k, v] : headers) r.headers.emplace(k, v);
  return r;
}

constexpr std::size_t kLimit = 1000;

TEST(Guards, LetsWellFormedRequestsThrough) {
  EXPECT_FALSE(server::guard(request("GET", "/healthz"), kLimit));
  EXPECT_FALSE(server::guard(request("HEAD", "/v1/info"), kLimit));
  EXPECT_FALSE(server::guard(request("GET", "/"), kLimit));
  EXPECT_FALSE(server::guard(request("GET", "/app.js"), kLimit));  // a file of the upload page
  EXPECT_FALSE(
      server::guard(request("POST", "/v1/swatches", {{"Content-Length", "1000"}}), kLimit));
  EXPECT_FALSE(server::guard(
      request("POST", "/v1/swatches", {{"Content-Length", "5"}, {"Content-Encoding", "identity"}}),
      kLimit));
}

TEST(Guards, UnknownPathIs404ListingEveryRoute) {
  auto p = server::guard(request("GET", "/v2/swatches"), kLimit);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 404);
  for (const auto& r : server::kRoutes) EXPECT_NE(p->detail.find(r.path), std::string::npos);
  EXPECT_EQ(server::route_list(),
            "POST /v1/swatches, POST /v1/jobs, GET /v1/jobs/{id}, DELETE /v1/jobs/{id}, "
            "GET /v1/jobs/{id}/result, GET /healthz, GET /readyz, GET /v1/info, GET /metrics and "
            "GET / (the upload page)");
}

TEST(Guards, AnIdSegmentMatchesOneNonEmptySegment) {
  EXPECT_FALSE(server::guard(request("GET", "/v1/jobs/abc123"), kLimit));
  EXPECT_FALSE(server::guard(request("DELETE", "/v1/jobs/abc123"), kLimit));
  EXPECT_FALSE(server::guard(request("HEAD", "/v1/jobs/abc123/result"), kLimit));
  EXPECT_EQ(server::find_route("/v1/jobs/abc123/result"), server::find_route("/v1/jobs/x/result"));
  for (const char* path : {"/v1/jobs/", "/v1/jobs//result", "/v1/jobs/a/b", "/v1/jobs/a/result/"}) {
    auto p = server::guard(request("GET", path), kLimit);
    ASSERT_TRUE(p) << path;
    EXPECT_EQ(p->status, 404) << path;
  }
  auto wrong = server::guard(request("DELETE", "/v1/jobs/abc/result"), kLimit);
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 405);
  EXPECT_EQ(server::route_regex(*server::find_route("/v1/jobs/a/result")),
            "/v1/jobs/([^/]+)/result");
}

TEST(Guards, WrongMethodIs405NamingTheAllowedOnes) {
  auto p = server::guard(request("GET", "/v1/swatches"), kLimit);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 405);
  EXPECT_EQ(p->code, "method_not_allowed");
  EXPECT_NE(p->detail.find("POST"), std::string::npos);
  auto q = server::guard(request("POST", "/readyz", {{"Content-Length", "0"}}), kLimit);
  ASSERT_TRUE(q);
  EXPECT_EQ(q->status, 405);
  auto page = server::guard(request("POST", "/style.css", {{"Content-Length", "0"}}), kLimit);
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 405);
}

TEST(Guards, BodyFramingIsCheckedBeforeTheRoute) {
  // A chunked request to an unknown path is a 411, not a 404: framing comes first.
  auto p = server::guard(request("POST", "/nowhere", {{"Transfer-Encoding", "chunked"}}), kLimit);
  ASSERT_TRUE(p);
  EXPECT_EQ(p->status, 411);
  auto gz = server::guard(
      request("POST", "/v1/swatches", {{"Content-Length", "5"}, {"Content-Encoding", " GZIP "}}),
      kLimit);
  ASSERT_TRUE(gz);
  EXPECT_EQ(gz->status, 415);
  auto range = server::guard(request("GET", "/healthz", {{"Range", "bytes=0-1"}}), kLimit);
  ASSERT_TRUE(range);
  EXPECT_EQ(range->status, 416);
}

TEST(Guards, ContentLengthMustBeOneDecimalNumberWithinTheLimit) {
  auto missing = server::guard(request("POST", "/v1/swatches"), kLimit);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 411);
  for (const char* bad : {"-1", "1e3", "0x10", "", "12345678901234567890"}) {
    auto p = server::guard(request("POST", "/v1/swatches", {{"Content-Length", bad}}), kLimit);
    ASSERT_TRUE(p) << bad;
    EXPECT_EQ(p->code, "malformed_upload") << bad;
  }
  auto twice = server::guard(
      request("POST", "/v1/swatches", {{"Content-Length", "1"}, {"Content-Length", "1"}}), kLimit);
  ASSERT_TRUE(twice);
  EXPECT_EQ(twice->code, "malformed_upload");
  auto big = server::guard(request("POST", "/v1/swatches", {{"Content-Length", "1001"}}), kLimit);
  ASSERT_TRUE(big);
  EXPECT_EQ(big->status, 413);
  EXPECT_NE(big->detail.find("1000 bytes (SWATCHD_MAX_BODY_BYTES)"), std::string::npos)
      << big->detail;
}

TEST(Guards, HttplibStatusesBecomeProblems) {
  EXPECT_EQ(server::problem_for_status(414, kLimit).code, "uri_too_long");
  EXPECT_EQ(server::problem_for_status(413, kLimit).code, "payload_too_large");
  EXPECT_EQ(server::problem_for_status(503, kLimit).code, "not_ready");
  EXPECT_EQ(server::problem_for_status(502, kLimit).code, "internal");
  EXPECT_EQ(server::problem_for_status(418, kLimit).code, "http_418");
}

}  // namespace
