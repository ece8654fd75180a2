// Hostile requests over raw sockets (threats T8-T12 of docs/threats.md): what httplib::Client
// would never send.
#include <chrono>
#include <sstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"

namespace {

using nlohmann::json;
using swatchd::testkit::connect_loopback;
using swatchd::testkit::raw_request;
using swatchd::testkit::RawResponse;
using swatchd::testkit::read_response;
using swatchd::testkit::RunningServer;
using swatchd::testkit::send_all;
using namespace std::chrono_literals;

constexpr const char* kRedGltf =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}}]})";

std::string post(const std::string& target, const std::string& headers, const std::string& body) {
  return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n" + headers + "\r\n" + body;
}

json expect_raw_problem(const RawResponse& r, int status, const std::string& code) {
  EXPECT_TRUE(r.ok) << "no HTTP answer (closed=" << r.closed << ")";
  if (!r.ok) return {};
  EXPECT_EQ(r.status, status) << r.head << r.body;
  EXPECT_EQ(r.header("Content-Type").value_or(""), "application/problem+json") << r.head;
  json body = json::parse(r.body, nullptr, false);
  EXPECT_FALSE(body.is_discarded()) << r.body;
  if (body.is_discarded()) return {};
  EXPECT_EQ(body.value("status", 0), status);
  EXPECT_EQ(body.value("code", ""), code);
  EXPECT_FALSE(body.value("detail", "").empty());
  return body;
}

TEST(HttpGuard, ChunkedBodyIsRefusedWith411) {
  RunningServer s;
  std::ostringstream hex;
  hex << std::hex << std::string(kRedGltf).size();
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: model/gltf+json\r\n"
                                      "Transfer-Encoding: chunked\r\n",
                                      hex.str() + "\r\n" + kRedGltf + "\r\n0\r\n\r\n"));
  expect_raw_problem(r, 411, "length_required");
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpGuard, ChunkedBodyWithContentLengthTooIsRefusedWith411) {
  RunningServer s;
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: model/gltf+json\r\nContent-Length: 5\r\n"
                                      "Transfer-Encoding: chunked\r\n",
                                      "0\r\n\r\n"));
  expect_raw_problem(r, 411, "length_required");
}

TEST(HttpGuard, GzipContentEncodingIsRefusedWith415) {
  RunningServer s;
  const std::string gz(
      "\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03\x03\x00\x00\x00\x00\x00\x00\x00\x00\x00", 20);
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: model/gltf+json\r\nContent-Encoding: gzip\r\n"
                                      "Content-Length: 20\r\n",
                                      gz));
  json p = expect_raw_problem(r, 415, "unsupported_media_type");
  EXPECT_NE(p.value("detail", "").find("Content-Encoding"), std::string::npos);
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpGuard, BrotliContentEncodingIsRefusedWith415) {
  RunningServer s;
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: model/gltf+json\r\nContent-Encoding: br\r\n"
                                      "Content-Length: 1\r\n",
                                      "x"));
  expect_raw_problem(r, 415, "unsupported_media_type");
}

TEST(HttpGuard, IdentityContentEncodingIsAccepted) {
  RunningServer s;
  const std::string body = kRedGltf;
  auto r =
      raw_request(s.port(), post("/v1/swatches?size=64",
                                 "Content-Type: model/gltf+json\r\nContent-Encoding: identity\r\n"
                                 "Content-Length: " +
                                     std::to_string(body.size()) + "\r\n",
                                 body));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.status, 200) << r.body;
}

TEST(HttpGuard, PostWithoutContentLengthIsRefusedWith411) {
  RunningServer s;
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  // A body delimited by closing the write side: httplib would read it without any bound.
  send_all(fd, post("/v1/swatches", "Content-Type: model/gltf+json\r\n", kRedGltf));
  ::shutdown(fd, SHUT_WR);
  RawResponse r = read_response(fd, 10s, start);
  ::close(fd);
  expect_raw_problem(r, 411, "length_required");
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpGuard, OversizedContentLengthIsRefusedWith413BeforeTheBodyIsRead) {
  swatchd::server::ServiceConfig config;
  config.limits.max_body_bytes = 1024;
  RunningServer s({}, config);
  // Only the headers are sent: the answer must come without waiting for the 10 GB.
  auto r = raw_request(s.port(),
                       post("/v1/swatches",
                            "Content-Type: model/gltf-binary\r\n"
                            "Content-Length: 10000000000\r\n",
                            ""),
                       5s);
  json p = expect_raw_problem(r, 413, "payload_too_large");
  EXPECT_NE(p.value("detail", "").find("1024"), std::string::npos) << p.dump();
  EXPECT_LT(r.elapsed, 4s);
}

TEST(HttpGuard, ContentLengthAtTheLimitIsAccepted) {
  const std::string body = kRedGltf;
  swatchd::server::ServiceConfig config;
  config.limits.max_body_bytes = body.size();
  RunningServer s({}, config);
  auto r = raw_request(s.port(), post("/v1/swatches?size=64",
                                      "Content-Type: model/gltf+json\r\nContent-Length: " +
                                          std::to_string(body.size()) + "\r\n",
                                      body));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.status, 200) << r.body;
}

TEST(HttpGuard, ExpectContinueWithOversizedBodyGets413Not100) {
  swatchd::server::ServiceConfig config;
  config.limits.max_body_bytes = 1024;
  RunningServer s({}, config);
  auto r = raw_request(s.port(),
                       post("/v1/swatches",
                            "Content-Type: model/gltf-binary\r\nExpect: 100-continue\r\n"
                            "Content-Length: 4096\r\n",
                            ""),
                       5s);
  expect_raw_problem(r, 413, "payload_too_large");
  EXPECT_EQ(r.head.find("100 Continue"), std::string::npos) << r.head;
}

TEST(HttpGuard, RepeatedContentLengthIsRefusedWith400) {
  RunningServer s;
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: model/gltf+json\r\nContent-Length: 4\r\n"
                                      "Content-Length: 40\r\n",
                                      "abcd"));
  expect_raw_problem(r, 400, "malformed_upload");
}

TEST(HttpGuard, NonNumericContentLengthIsRefusedWith400) {
  RunningServer s;
  auto r = raw_request(
      s.port(),
      post("/v1/swatches", "Content-Type: model/gltf+json\r\nContent-Length: -1\r\n", ""));
  expect_raw_problem(r, 400, "malformed_upload");
}

TEST(HttpGuard, MultiRangeIsRefusedWith416AndNotAmplified) {
  RunningServer s;
  std::string ranges = "bytes=0-";
  for (int i = 0; i < 1500; ++i) ranges += ",0-";
  auto r =
      raw_request(s.port(), "GET /v1/info HTTP/1.1\r\nHost: x\r\nRange: " + ranges + "\r\n\r\n");
  expect_raw_problem(r, 416, "range_not_satisfiable");
  EXPECT_LT(r.body.size(), 1024u);
  EXPECT_FALSE(r.header("Content-Range").has_value());
}

TEST(HttpGuard, SingleRangeIsRefusedWith416AndTheProblemIsWhole) {
  RunningServer s;
  auto r = raw_request(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nRange: bytes=0-0\r\n\r\n");
  expect_raw_problem(r, 416, "range_not_satisfiable");  // parses as JSON: not sliced to 1 byte
}

TEST(HttpGuard, MalformedRangeIsStillAProblem) {
  RunningServer s;
  auto r = raw_request(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nRange: lines=a-b\r\n\r\n");
  expect_raw_problem(r, 416, "range_not_satisfiable");
}

TEST(HttpGuard, CrlfInQueryNeverReachesResponseHeaders) {
  RunningServer s;
  const std::string body = kRedGltf;
  auto r = raw_request(s.port(), post("/v1/swatches?material=%0D%0AX-Injected:%20yes&environment="
                                      "x%0d%0aSet-Cookie:%20evil=1",
                                      "Content-Type: model/gltf+json\r\nContent-Length: " +
                                          std::to_string(body.size()) + "\r\n",
                                      body));
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.head.find("X-Injected"), std::string::npos) << r.head;
  EXPECT_EQ(r.head.find("Set-Cookie"), std::string::npos) << r.head;
  EXPECT_EQ(r.head.find("evil"), std::string::npos) << r.head;
}

TEST(HttpGuard, PercentEncodedCrlfInRequestHeaderIsNotReflected) {
  RunningServer s;
  auto r =
      raw_request(s.port(),
                  "GET /v2/missing HTTP/1.1\r\nHost: x\r\nX-Trace: a%0D%0AX-Injected:%20yes\r\n"
                  "Origin: http://evil%0d%0aSet-Cookie:%20a=b\r\n\r\n");
  expect_raw_problem(r, 404, "not_found");
  EXPECT_EQ(r.head.find("X-Injected"), std::string::npos) << r.head;
  EXPECT_EQ(r.head.find("Set-Cookie"), std::string::npos) << r.head;
}

TEST(HttpGuard, SlowHeaderSenderIsDisconnectedByTheReadTimeout) {
  swatchd::server::HttpConfig config;
  config.read_timeout = 1s;
  RunningServer s(config);
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  send_all(fd, "POST /v1/swatches HTTP/1.1\r\nHost: x\r\nContent-Ty");  // then nothing
  RawResponse r = read_response(fd, 8s, start);
  ::close(fd);
  EXPECT_TRUE(r.closed) << "server kept a stalled connection open";
  EXPECT_LT(r.elapsed, 4s);
  EXPECT_NE(r.status, 200);
}

TEST(HttpGuard, SlowBodySenderIsDisconnectedByTheReadTimeout) {
  swatchd::server::HttpConfig config;
  config.read_timeout = 1s;
  RunningServer s(config);
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  send_all(fd, post("/v1/swatches", "Content-Type: model/gltf+json\r\nContent-Length: 1000\r\n",
                    "{\"asset\""));  // 8 of 1000 bytes, then nothing
  RawResponse r = read_response(fd, 8s, start);
  ::close(fd);
  EXPECT_TRUE(r.closed);
  EXPECT_LT(r.elapsed, 4s);
  if (r.ok) {
    EXPECT_EQ(r.status, 400) << r.body;
  }
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpGuard, OneRequestPerConnection) {
  RunningServer s;
  // Two pipelined requests: the second must not be answered on this connection.
  auto r = raw_request(s.port(),
                       "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"
                       "GET /v1/info HTTP/1.1\r\nHost: x\r\n\r\n");
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.header("Connection").value_or(""), "close");
  EXPECT_EQ(r.body.find("HTTP/1.1"), std::string::npos) << r.body;
  EXPECT_TRUE(r.closed);
}

TEST(HttpGuard, GarbageRequestLineIsA400Problem) {
  RunningServer s;
  auto r = raw_request(s.port(), "HELLO\r\n\r\n");
  expect_raw_problem(r, 400, "bad_request");
}

TEST(HttpGuard, OverlongUriIsA414Problem) {
  RunningServer s;
  auto r = raw_request(s.port(),
                       "GET /healthz?x=" + std::string(9000, 'a') + " HTTP/1.1\r\nHost: x\r\n\r\n");
  expect_raw_problem(r, 414, "uri_too_long");
}

TEST(HttpGuard, OverlongHeaderLineIsRefused) {
  RunningServer s;
  auto r = raw_request(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " +
                                     std::string(100000, 'a') + "\r\n\r\n");
  // The header gate holds 32 KiB of request head: past that, 431 before httplib parses a byte.
  json body = expect_raw_problem(r, 431, "header_too_large");
  EXPECT_EQ(body.value("request_id", ""), r.header("X-Request-Id").value_or("?"));
}

TEST(HttpGuard, AFloodOfShortHeadersIsRefusedWith431) {
  RunningServer s;
  std::string flood;
  for (int i = 0; i < 5000; ++i) flood += "X-" + std::to_string(i) + ": v\r\n";
  auto r = raw_request(s.port(), "GET /healthz HTTP/1.1\r\nHost: x\r\n" + flood + "\r\n");
  expect_raw_problem(r, 431, "header_too_large");
}

TEST(HttpGuard, UppercaseMultipartTypeIsRefusedCleanly) {
  RunningServer s;
  const std::string body = "--b\r\nContent-Disposition: form-data; name=\"gltf\"\r\n\r\n" +
                           std::string(kRedGltf) + "\r\n--b--\r\n";
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: Multipart/Form-Data; boundary=b\r\n"
                                      "Content-Length: " +
                                          std::to_string(body.size()) + "\r\n",
                                      body));
  ASSERT_TRUE(r.ok);
  EXPECT_NE(r.status, 500) << r.body;
  EXPECT_LT(r.status, 500);
}

TEST(HttpGuard, MultipartWithOverlongBoundaryIsRefusedWith400) {
  RunningServer s;
  const std::string boundary(200, 'b');
  const std::string body = "--" + boundary + "\r\n\r\nx\r\n--" + boundary + "--\r\n";
  auto r =
      raw_request(s.port(), post("/v1/swatches",
                                 "Content-Type: multipart/form-data; boundary=" + boundary +
                                     "\r\nContent-Length: " + std::to_string(body.size()) + "\r\n",
                                 body));
  json p = expect_raw_problem(r, 400, "malformed_upload");
  EXPECT_NE(p.value("detail", "").find("70"), std::string::npos);
}

TEST(HttpGuard, TruncatedMultipartBodyIs400) {
  RunningServer s;
  const std::string body =
      "--b\r\nContent-Disposition: form-data; name=\"gltf\"; filename=\"a.gltf\"\r\n\r\n" +
      std::string(kRedGltf);  // no closing delimiter
  auto r = raw_request(s.port(), post("/v1/swatches",
                                      "Content-Type: multipart/form-data; boundary=b\r\n"
                                      "Content-Length: " +
                                          std::to_string(body.size()) + "\r\n",
                                      body));
  expect_raw_problem(r, 400, "malformed_upload");
  EXPECT_EQ(s.renderer().entered(), 0);
}

TEST(HttpGuard, DripFeedingSenderIsCutOffByTheRequestDeadline) {
  swatchd::server::HttpConfig config;
  config.read_timeout = 1s;           // each byte arrives well within this...
  config.request_read_deadline = 2s;  // ...but the request as a whole may not take longer
  RunningServer s(config);
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  const std::string request = "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: " + std::string(40, 'a');
  bool cut = false;
  for (char c : request) {
    if (!send_all(fd, std::string(1, c))) {
      cut = true;
      break;
    }
    std::this_thread::sleep_for(200ms);
    if (std::chrono::steady_clock::now() - start > 6s) break;
  }
  RawResponse r = read_response(fd, 3s, std::chrono::steady_clock::now());
  ::close(fd);
  EXPECT_TRUE(cut || r.closed) << "a drip-fed request was allowed to run for 6 s";
  EXPECT_NE(r.status, 200);
}

TEST(HttpGuard, RefusedBodyStillLetsTheClientReadThe413) {
  swatchd::server::ServiceConfig limits;
  limits.limits.max_body_bytes = 1024;
  RunningServer s({}, limits);
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(s.port());
  ASSERT_GE(fd, 0);
  const std::string body(2u << 20, 'x');
  // A client that sends its whole body before reading, as most do: the server refuses before
  // reading it, and must not reset the connection under the answer.
  std::thread sender([&] {
    send_all(fd, post("/v1/swatches",
                      "Content-Type: model/gltf-binary\r\nContent-Length: " +
                          std::to_string(body.size()) + "\r\n",
                      body));
  });
  RawResponse r = read_response(fd, 10s, start);
  sender.join();
  ::close(fd);
  expect_raw_problem(r, 413, "payload_too_large");
}

}  // namespace
