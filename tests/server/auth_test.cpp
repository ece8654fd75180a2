// Bearer tokens: parsing the file, 401 with WWW-Authenticate, rotation on reload, open routes,
// and nothing checked without a file.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "http_harness.hpp"
#include "server/auth.hpp"

namespace {

namespace sv = swatchd::server;
using swatchd::testkit::RunningServer;

constexpr const char* kRed =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}}]})";

struct TokenFile {
  std::filesystem::path path = std::filesystem::temp_directory_path() /
                               ("swatchd-tokens-" + std::to_string(::getpid()) + "-" +
                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  explicit TokenFile(const std::string& text) { write(text); }
  ~TokenFile() { std::filesystem::remove(path); }
  void write(const std::string& text) const { std::ofstream(path, std::ios::trunc) << text; }
};

std::unique_ptr<sv::Auth> make_auth(const TokenFile& f, bool protect_metrics = false) {
  auto a = sv::Auth::create({f.path.string(), protect_metrics});
  EXPECT_TRUE(a) << (a ? "" : a.error().detail);
  return a ? std::move(*a) : nullptr;
}

httplib::Request request(const std::string& path, const std::string& authorization = "") {
  httplib::Request r;
  r.path = path;
  if (!authorization.empty()) r.set_header("Authorization", authorization);
  return r;
}

TEST(AuthTokens, FileHoldsOneTokenALineSkippingBlanksAndComments) {
  EXPECT_EQ(sv::parse_tokens("a\n\n# old one\n  b \r\nc"),
            (std::vector<std::string>{"a", "b", "c"}));
}

TEST(AuthTokens, MissingOrEmptyFileIsAnError) {
  EXPECT_FALSE(sv::Auth::create({"/nonexistent/swatchd-tokens", false}));
  TokenFile empty("# nothing\n\n");
  EXPECT_FALSE(sv::Auth::create({empty.path.string(), false}));
}

TEST(AuthTokens, EitherOfTwoTokensPassesAndOthersAre401) {
  TokenFile f("old-token\nnew-token\n");
  auto auth = make_auth(f);
  ASSERT_TRUE(auth);
  EXPECT_FALSE(auth->check(request("/v1/swatches", "Bearer old-token")));
  EXPECT_FALSE(auth->check(request("/v1/swatches", "bearer new-token")));
  const auto missing = auth->check(request("/v1/swatches"));
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->problem.status, 401);
  EXPECT_EQ(missing->problem.code, "unauthorized");
  EXPECT_EQ(missing->challenge, R"(Bearer realm="swatchd")");
  const auto wrong = auth->check(request("/v1/info", "Bearer new-tokeN"));
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->challenge, R"(Bearer realm="swatchd", error="invalid_token")");
  EXPECT_TRUE(auth->check(request("/v1/info", "Basic bmV3LXRva2Vu")));
  EXPECT_TRUE(auth->check(request("/v1/info", "Bearer new-token-and-more")));
}

TEST(AuthTokens, ProbesStayOpenAndMetricsUnlessClosed) {
  TokenFile f("t1\n");
  auto open = make_auth(f);
  auto closed = make_auth(f, true);
  ASSERT_TRUE(open && closed);
  for (const char* p : {"/healthz", "/readyz", "/"}) EXPECT_FALSE(open->check(request(p))) << p;
  EXPECT_FALSE(open->check(request("/metrics")));
  EXPECT_TRUE(closed->check(request("/metrics")));
  EXPECT_FALSE(closed->check(request("/metrics", "Bearer t1")));
  EXPECT_FALSE(closed->check(request("/healthz")));
}

TEST(AuthTokens, ReloadRotatesAndABrokenFileKeepsTheTokensInForce) {
  TokenFile f("first\n");
  auto auth = make_auth(f);
  ASSERT_TRUE(auth);
  f.write("second\n");
  auto n = auth->reload();
  ASSERT_TRUE(n);
  EXPECT_EQ(*n, 1u);
  EXPECT_TRUE(auth->check(request("/v1/info", "Bearer first")));
  EXPECT_FALSE(auth->check(request("/v1/info", "Bearer second")));
  f.write("\n");  // emptied by mistake
  EXPECT_FALSE(auth->reload());
  EXPECT_FALSE(auth->check(request("/v1/info", "Bearer second")));
}

TEST(AuthHttp, SwatchesNeedTheTokenAndAnswer401ProblemWithChallenge) {
  TokenFile f("s3cret\n");
  auto auth = make_auth(f);
  ASSERT_TRUE(auth);
  swatchd::server::HttpConfig http;
  http.auth = auth.get();
  RunningServer s(http);
  auto denied = s.client()->Post("/v1/swatches?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->status, 401);
  EXPECT_EQ(denied->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_EQ(denied->get_header_value("WWW-Authenticate"), R"(Bearer realm="swatchd")");
  EXPECT_EQ(s.renderer().entered(), 0);
  auto allowed = s.client()->Post("/v1/swatches?size=32", {{"Authorization", "Bearer s3cret"}},
                                  kRed, "model/gltf+json");
  ASSERT_TRUE(allowed);
  EXPECT_EQ(allowed->status, 200);
  auto health = s.client()->Get("/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  auto info = s.client()->Get("/v1/info");
  ASSERT_TRUE(info);
  EXPECT_EQ(info->status, 401);
}

TEST(AuthHttp, WithoutAFileNothingNeedsAToken) {
  RunningServer s;
  auto res = s.client()->Get("/v1/info");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
}

}  // namespace
