// Async jobs over a real HTTP server (fake renderer): submit -> 202 + Location, poll, the result
// byte for byte what /v1/swatches answers (Content-Type and ETag too), cancel, 404 naming the id,
// 409 while not done, a full store 503 + Retry-After, a token-protected job, the {id} routes'
// 405 + Allow and their metrics label.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"
#include "server/auth.hpp"

namespace {

namespace sv = swatchd::server;
using namespace std::chrono_literals;
using swatchd::testkit::raw_request;
using swatchd::testkit::RunningServer;

constexpr const char* kRed =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}},{"name":"blue","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[0,0,1,1]}}]})";
constexpr const char* kQuery = "?size=32&ior=1.0,1.5";

// No result cache: the job's bytes and /v1/swatches' bytes are two renders.
sv::ServiceConfig no_cache() {
  sv::ServiceConfig s;
  s.limits.result_cache_bytes = 0;
  return s;
}

nlohmann::json body_json(const httplib::Result& r) {
  return nlohmann::json::parse(r->body, nullptr, false);
}

// Polls the job until its status is not queued or running (or 10 s passed).
nlohmann::json wait_finished(httplib::Client& c, const std::string& location,
                             const httplib::Headers& headers = {}) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  nlohmann::json j;
  while (std::chrono::steady_clock::now() < end) {
    auto r = c.Get(location.c_str(), headers);
    if (!r || r->status != 200) return nullptr;
    j = body_json(r);
    const std::string status = j.value("status", "");
    if (status != "queued" && status != "running") return j;
    std::this_thread::sleep_for(10ms);
  }
  return j;
}

TEST(HttpJobs, SubmitPollAndFetchTheBytesSwatchesAnswers) {
  RunningServer s({}, no_cache());
  auto c = s.client();
  auto submitted = c->Post((std::string("/v1/jobs") + kQuery).c_str(), kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  const auto j = body_json(submitted);
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(location, "/v1/jobs/" + j.value("id", ""));
  EXPECT_EQ(j.value("id", "").size(), 32u);  // 128 random bits, hex
  EXPECT_TRUE(j["status"] == "queued" || j["status"] == "running" || j["status"] == "done") << j;
  EXPECT_TRUE(j.contains("created"));

  const auto done = wait_finished(*c, location);
  ASSERT_EQ(done.value("status", ""), "done") << done;
  EXPECT_EQ(done["progress"]["done"], 4);  // 2 materials x 2 IORs
  EXPECT_EQ(done["progress"]["total"], 4);
  EXPECT_TRUE(done.contains("started") && done.contains("finished")) << done;
  EXPECT_EQ(done.value("result", ""), location + "/result");

  auto result = c->Get((location + "/result").c_str());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  auto direct = c->Post((std::string("/v1/swatches") + kQuery).c_str(), kRed, "model/gltf+json");
  ASSERT_TRUE(direct);
  ASSERT_EQ(direct->status, 200);
  // The job renders its 4 swatches in 4 parts (its progress), /v1/swatches in one.
  EXPECT_EQ(s.renderer().completed(), 5) << "the job and /v1/swatches did not each render";
  EXPECT_EQ(result->body, direct->body);
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  EXPECT_EQ(result->get_header_value("Content-Type"), direct->get_header_value("Content-Type"));
  EXPECT_FALSE(result->get_header_value("ETag").empty());
  EXPECT_EQ(result->get_header_value("ETag"), direct->get_header_value("ETag"));
  EXPECT_EQ(result->get_header_value("Swatch-Iors"), direct->get_header_value("Swatch-Iors"));

  auto revalidated =
      c->Get((location + "/result").c_str(), {{"If-None-Match", result->get_header_value("ETag")}});
  ASSERT_TRUE(revalidated);
  EXPECT_EQ(revalidated->status, 304);
}

TEST(HttpJobs, ResultWhileRunningIs409AndCancelDropsIt) {
  RunningServer s({}, no_cache());
  s.renderer().block();
  auto c = s.client();
  auto submitted = c->Post("/v1/jobs?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  ASSERT_TRUE(s.renderer().wait_entered(1));
  auto running = c->Get(location.c_str());
  ASSERT_TRUE(running);
  EXPECT_EQ(body_json(running).value("status", ""), "running") << running->body;
  auto early = c->Get((location + "/result").c_str());
  ASSERT_TRUE(early);
  EXPECT_EQ(early->status, 409);
  EXPECT_EQ(early->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_NE(early->body.find("\"job_not_done\""), std::string::npos) << early->body;
  EXPECT_EQ(early->get_header_value("Retry-After"), "1");

  auto cancelled = c->Delete(location.c_str());
  ASSERT_TRUE(cancelled);
  EXPECT_EQ(cancelled->status, 204);
  s.renderer().unblock();
  const auto end = wait_finished(*c, location);
  EXPECT_EQ(end.value("status", ""), "cancelled") << end;
  EXPECT_EQ(s.renderer().completed(), 2) << "it rendered (2 parts); its result is dropped";
  auto gone = c->Get((location + "/result").c_str());
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, 409);
  EXPECT_NE(gone->body.find("\"job_cancelled\""), std::string::npos) << gone->body;
}

TEST(HttpJobs, ProgressCountsTheSwatchesWhileTheJobRuns) {
  RunningServer s({}, no_cache());
  auto c = s.client();
  // 2 materials x 3 IORs: 6 swatches, rendered one part each; the third part is held.
  s.renderer().hold_from(3);
  auto submitted = c->Post("/v1/jobs?size=32&ior=1.0,1.5,2.0", kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  ASSERT_TRUE(s.renderer().wait_entered(3));
  auto mid = body_json(c->Get(location.c_str()));
  EXPECT_EQ(mid.value("status", ""), "running") << mid;
  EXPECT_EQ(mid["progress"]["done"], 2) << mid;
  EXPECT_EQ(mid["progress"]["total"], 6) << mid;
  s.renderer().unblock();
  const auto done = wait_finished(*c, location);
  ASSERT_EQ(done.value("status", ""), "done") << done;
  EXPECT_EQ(done["progress"]["done"], 6);
  EXPECT_EQ(done["progress"]["total"], 6);
  // In parts or not, the bytes are those of /v1/swatches.
  auto result = c->Get((location + "/result").c_str());
  auto direct = c->Post("/v1/swatches?size=32&ior=1.0,1.5,2.0", kRed, "model/gltf+json");
  ASSERT_TRUE(result && direct);
  ASSERT_EQ(result->status, 200);
  ASSERT_EQ(direct->status, 200);
  EXPECT_EQ(result->body, direct->body);
  EXPECT_EQ(result->get_header_value("ETag"), direct->get_header_value("ETag"));

  // Monte Carlo swatches do not render alike alone and together: one dispatch, 0 then all.
  s.renderer().block();
  const int before = s.renderer().entered();
  auto mc = c->Post("/v1/jobs?size=32&ior=1.0,1.5&integrator=monte-carlo", kRed, "model/gltf+json");
  ASSERT_TRUE(mc);
  ASSERT_EQ(mc->status, 202) << mc->body;
  ASSERT_TRUE(s.renderer().wait_entered(before + 1))
      << c->Get(mc->get_header_value("Location").c_str())->body;
  auto held = body_json(c->Get(mc->get_header_value("Location").c_str()));
  EXPECT_EQ(held["progress"]["done"], 0) << held;
  EXPECT_EQ(held["progress"]["total"], 4) << held;
  s.renderer().unblock();
  const auto mc_done = wait_finished(*c, mc->get_header_value("Location"));
  ASSERT_EQ(mc_done.value("status", ""), "done") << mc_done;
  EXPECT_EQ(mc_done["progress"]["done"], 4);
  EXPECT_EQ(s.renderer().entered(), before + 1) << "a Monte Carlo job was split";
}

TEST(HttpJobs, AQueuedJobCancelledNeverRuns) {
  sv::HttpConfig http;
  http.jobs.threads = 1;
  RunningServer s(http, no_cache());
  s.renderer().block();
  auto c = s.client();
  auto first = c->Post("/v1/jobs?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(first);
  ASSERT_TRUE(s.renderer().wait_entered(1));
  auto second = c->Post("/v1/jobs?size=16", kRed, "model/gltf+json");
  ASSERT_TRUE(second);
  ASSERT_EQ(second->status, 202);
  const std::string queued = second->get_header_value("Location");
  EXPECT_EQ(body_json(c->Get(queued.c_str())).value("status", ""), "queued");
  auto del = c->Delete(queued.c_str());
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 204);
  EXPECT_EQ(body_json(c->Get(queued.c_str())).value("status", ""), "cancelled");
  s.renderer().unblock();
  EXPECT_EQ(wait_finished(*c, first->get_header_value("Location")).value("status", ""), "done");
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(s.renderer().entered(), 2) << "the cancelled job rendered (the first has 2 parts)";
}

TEST(HttpJobs, UnknownIdIs404NamingItOnEveryJobRoute) {
  RunningServer s;
  auto c = s.client();
  const std::string id = "0123456789abcdef0123456789abcdef";
  for (const std::string& path : {"/v1/jobs/" + id, "/v1/jobs/" + id + "/result"}) {
    auto r = c->Get(path.c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 404) << path;
    EXPECT_EQ(r->get_header_value("Content-Type"), "application/problem+json");
    EXPECT_NE(r->body.find("'" + id + "'"), std::string::npos) << r->body;
  }
  auto del = c->Delete(("/v1/jobs/" + id).c_str());
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 404);
  EXPECT_NE(del->body.find(id), std::string::npos) << del->body;
}

TEST(HttpJobs, AFullStoreIs503WithRetryAfter) {
  sv::HttpConfig http;
  http.jobs.max_jobs = 1;
  RunningServer s(http);
  s.renderer().block();
  auto c = s.client();
  auto first = c->Post("/v1/jobs?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 202);
  auto full = c->Post("/v1/jobs?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(full);
  EXPECT_EQ(full->status, 503);
  EXPECT_NE(full->body.find("\"busy\""), std::string::npos) << full->body;
  EXPECT_NE(full->body.find("job store"), std::string::npos) << full->body;
  EXPECT_FALSE(full->get_header_value("Retry-After").empty());
}

TEST(HttpJobs, BadOptionsAreRefusedAtSubmit) {
  RunningServer s;
  auto r = s.client()->Post("/v1/jobs?ior=0.5", kRed, "model/gltf+json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422);
  EXPECT_NE(r->body.find("\"field\":\"ior\""), std::string::npos) << r->body;
  auto type = s.client()->Post("/v1/jobs", kRed, "text/plain");
  ASSERT_TRUE(type);
  EXPECT_EQ(type->status, 415);
}

TEST(HttpJobs, AFailedJobsResultIsTheProblemSwatchesWouldAnswer) {
  RunningServer s;
  auto c = s.client();
  const char* broken = R"({"asset":{"version":"2.0"},"materials":[{"pbrMetallicRoughness":)"
                       R"({"roughnessFactor":1.5}}]})";
  auto submitted = c->Post("/v1/jobs?size=32", broken, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  const auto failed = wait_finished(*c, location);
  ASSERT_EQ(failed.value("status", ""), "failed") << failed;
  EXPECT_EQ(failed["problem"]["code"], "invalid_gltf") << failed;
  auto result = c->Get((location + "/result").c_str());
  auto direct = c->Post("/v1/swatches?size=32", broken, "model/gltf+json");
  ASSERT_TRUE(result && direct);
  EXPECT_EQ(result->status, 422);
  EXPECT_EQ(result->status, direct->status);
  EXPECT_EQ(body_json(result)["detail"], body_json(direct)["detail"]);
}

TEST(HttpJobs, TokensProtectEveryJobRoute) {
  const auto path =
      std::filesystem::temp_directory_path() / ("swatchd-job-tokens-" + std::to_string(::getpid()));
  std::ofstream(path) << "s3cret\n";
  auto auth = sv::Auth::create({path.string(), false});
  ASSERT_TRUE(auth);
  sv::HttpConfig http;
  http.auth = auth->get();
  RunningServer s(http);
  auto c = s.client();
  auto denied = c->Post("/v1/jobs?size=32", kRed, "model/gltf+json");
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->status, 401);
  EXPECT_FALSE(denied->get_header_value("WWW-Authenticate").empty());
  const httplib::Headers token = {{"Authorization", "Bearer s3cret"}};
  auto submitted = c->Post("/v1/jobs?size=32", token, kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  for (const std::string& p : {location, location + "/result"}) {
    auto r = c->Get(p.c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 401) << p;
  }
  EXPECT_EQ(c->Delete(location.c_str())->status, 401);
  EXPECT_EQ(wait_finished(*c, location, token).value("status", ""), "done");
  auto result = c->Get((location + "/result").c_str(), token);
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 200);
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  std::filesystem::remove(path);
}

TEST(HttpJobs, IdRoutesAnswer405WithAllowAndMetricsLabelThePattern) {
  RunningServer s;
  const std::string id = "feedfeedfeedfeedfeedfeedfeedfeed";
  auto r = raw_request(s.port(),
                       "PUT /v1/jobs/" + id + " HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n");
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.status, 405);
  EXPECT_EQ(r.header("Allow").value_or(""), "GET, HEAD, DELETE");
  auto post = raw_request(
      s.port(), "POST /v1/jobs/" + id + "/result HTTP/1.1\r\nHost: x\r\nContent-Length: 0\r\n\r\n");
  ASSERT_TRUE(post.ok);
  EXPECT_EQ(post.status, 405);
  EXPECT_EQ(post.header("Allow").value_or(""), "GET, HEAD");
  auto get = raw_request(s.port(), "GET /v1/jobs HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(get.status, 405);
  EXPECT_EQ(get.header("Allow").value_or(""), "POST");
  auto nested = raw_request(s.port(), "GET /v1/jobs/" + id + "/other HTTP/1.1\r\nHost: x\r\n\r\n");
  EXPECT_EQ(nested.status, 404);
  s.client()->Get(("/v1/jobs/" + id).c_str());
  std::string scraped;  // the request is counted once its connection is done: poll a little
  for (int i = 0; i < 100 && scraped.find("route=\"/v1/jobs/{id}\"") == std::string::npos; ++i) {
    std::this_thread::sleep_for(10ms);
    auto metrics = s.client()->Get("/metrics");
    ASSERT_TRUE(metrics);
    scraped = metrics->body;
  }
  EXPECT_NE(scraped.find("route=\"/v1/jobs/{id}\""), std::string::npos) << scraped;
  EXPECT_EQ(scraped.find(id), std::string::npos) << "an id became a label";
}

}  // namespace
