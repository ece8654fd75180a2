// The upload page's files (server/static_page.hpp): each served at its path from the copy in the
// binary, with its Content-Type, the 'self'-only Content-Security-Policy, an ETag that answers
// If-None-Match with 304, and the guards' 405 for other methods.
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "http_harness.hpp"
#include "server/static_page.hpp"
#include "tests/support/build_paths.hpp"

namespace {

using swatchd::server::answer_static;
using swatchd::server::find_static_file;
using swatchd::server::kStaticContentSecurityPolicy;
using swatchd::server::static_content_type;
using swatchd::server::static_files;
using swatchd::testkit::RunningServer;

std::string source_file(const std::string& name) {
  std::ifstream in(std::string(swatchd::test::source_dir()) + "/server/static/" + name,
                   std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(StaticPage, EmbeddedFilesEqualTheSourceFiles) {
  ASSERT_NE(find_static_file("/"), nullptr) << "index.html is not embedded";
  for (const char* name : {"index.html", "app.js", "favicon.png", "files.js", "style.css"}) {
    const std::string path = std::string(name) == "index.html" ? "/" : "/" + std::string(name);
    const auto* f = find_static_file(path);
    ASSERT_NE(f, nullptr) << path;
    const std::string source = source_file(name);
    ASSERT_FALSE(source.empty()) << name;
    EXPECT_EQ(std::string(f->body), source) << name << " differs from server/static/" << name;
  }
}

TEST(StaticPage, ContentTypesFollowTheExtension) {
  EXPECT_EQ(static_content_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(static_content_type("app.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(static_content_type("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(static_content_type("favicon.png"), "image/png");
  EXPECT_EQ(static_content_type("notes"), "application/octet-stream");
}

TEST(StaticPage, EtagsAreStrongQuotedAndDifferPerFile) {
  std::set<std::string> seen;
  for (const auto& f : static_files()) {
    EXPECT_EQ(f.etag.size(), 18u) << f.etag;
    EXPECT_EQ(f.etag.front(), '"');
    EXPECT_EQ(f.etag.back(), '"');
    EXPECT_TRUE(seen.insert(f.etag).second) << f.path << " shares its ETag";
  }
}

TEST(StaticPage, MatchingEtagAnswers304WithoutBody) {
  const auto* f = find_static_file("/app.js");
  ASSERT_NE(f, nullptr);
  const auto fresh = answer_static(*f, "");
  EXPECT_EQ(fresh.status, 200);
  EXPECT_EQ(fresh.body.size(), f->body.size());
  const auto cached = answer_static(*f, f->etag);
  EXPECT_EQ(cached.status, 304);
  EXPECT_TRUE(cached.body.empty());
  EXPECT_EQ(answer_static(*f, "\"stale\"").status, 200);
}

TEST(StaticPageHttp, EveryFileIsServedWithTypePolicyAndCacheHeaders) {
  RunningServer s;
  for (const auto& f : static_files()) {
    auto res = s.client()->Get(f.path);
    ASSERT_TRUE(res) << f.path;
    EXPECT_EQ(res->status, 200) << f.path << ": " << res->body;
    EXPECT_EQ(res->body, std::string(f.body)) << f.path;
    EXPECT_EQ(res->get_header_value("Content-Type"), f.content_type) << f.path;
    EXPECT_EQ(res->get_header_value("Content-Security-Policy"), kStaticContentSecurityPolicy);
    EXPECT_EQ(res->get_header_value("Cache-Control"), "no-cache") << f.path;
    EXPECT_EQ(res->get_header_value("ETag"), f.etag) << f.path;
    EXPECT_EQ(res->get_header_value("X-Content-Type-Options"), "nosniff") << f.path;
  }
}

TEST(StaticPageHttp, RootIsTheHtmlPageThatLoadsOnlyItsOwnFiles) {
  RunningServer s;
  auto res = s.client()->Get("/");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  EXPECT_NE(res->body.find("<script type=\"module\" src=\"app.js\">"), std::string::npos);
  EXPECT_NE(res->body.find("<link rel=\"stylesheet\" href=\"style.css\">"), std::string::npos);
  EXPECT_EQ(res->body.find("http://"), std::string::npos) << "the page names another origin";
  EXPECT_EQ(res->body.find("https://"), std::string::npos) << "the page names another origin";
  EXPECT_EQ(res->body.find("<style"), std::string::npos) << "inline style: CSP refuses it";
  EXPECT_EQ(res->body.find("style=\""), std::string::npos) << "inline style: CSP refuses it";
}

TEST(StaticPageHttp, RevalidationWithTheEtagIs304) {
  RunningServer s;
  auto first = s.client()->Get("/style.css");
  ASSERT_TRUE(first);
  const std::string etag = first->get_header_value("ETag");
  ASSERT_FALSE(etag.empty());
  auto again = s.client()->Get("/style.css", {{"If-None-Match", etag}});
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
  EXPECT_EQ(again->get_header_value("ETag"), etag);
  auto other = s.client()->Get("/style.css", {{"If-None-Match", "\"0000000000000000\""}});
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
}

TEST(StaticPageHttp, HeadAnswersHeadersWithoutBody) {
  RunningServer s;
  auto res = s.client()->Head("/");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_TRUE(res->body.empty());
  EXPECT_EQ(res->get_header_value("Content-Type"), "text/html; charset=utf-8");
}

TEST(StaticPageHttp, PostToThePageIs405WithAllow) {
  RunningServer s;
  auto res = s.client()->Post("/", "x", "text/plain");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 405);
  EXPECT_EQ(res->get_header_value("Allow"), "GET, HEAD");
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/problem+json");
}

TEST(StaticPageHttp, APathLikeAFileButNotOneIs404) {
  RunningServer s;
  // httplib routes by regex; the '.' of "/app.js" must not match another character.
  for (const char* path : {"/appXjs", "/app.js/", "/index.html", "/static/app.js"}) {
    auto res = s.client()->Get(path);
    ASSERT_TRUE(res) << path;
    EXPECT_EQ(res->status, 404) << path;
  }
}

}  // namespace
