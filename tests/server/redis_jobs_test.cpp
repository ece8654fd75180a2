// The Redis job store against a real redis-server on a free loopback port (skipped, saying so,
// when Debian's redis-server is not installed): two servers sharing it see each other's jobs
// (submit on one, poll, fetch and cancel on the other), in-process over the fake renderer and as
// two `swatchd serve` processes; the store's bound in bytes; a replica SIGKILLed mid-render has
// its job finished by another, and a job that loses two replicas fails with worker_crashed;
// plus the byte codec of the stored jobs.
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "http_harness.hpp"
#include "serve_process.hpp"
#include "server/job_codec.hpp"
#include "server/redis_client.hpp"

extern char** environ;

namespace {

namespace sv = swatchd::server;
using namespace std::chrono_literals;
using swatchd::testkit::RunningServer;
using swatchd::testkit::ServeProcess;

constexpr const char* kRedisServer = "/usr/bin/redis-server";
constexpr const char* kRed =
    R"({"asset":{"version":"2.0"},"materials":[{"name":"red","pbrMetallicRoughness":)"
    R"({"baseColorFactor":[1,0,0,1]}}]})";

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) != 0) {
    ::close(fd);
    return 0;
  }
  ::close(fd);
  return ntohs(a.sin_port);
}

// redis-server on 127.0.0.1:<free port>, nothing saved, ended by the destructor (its own pid).
class RedisServer {
 public:
  RedisServer() {
    port_ = free_port();
    const std::string port = std::to_string(port_);
    std::vector<std::string> args = {kRedisServer, "--port",     port,     "--bind",
                                     "127.0.0.1",  "--save",     "",       "--appendonly",
                                     "no",         "--loglevel", "warning"};
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (::posix_spawn(&pid_, kRedisServer, nullptr, nullptr, argv.data(), environ) != 0) pid_ = -1;
    sv::RedisClient c({"127.0.0.1", port_, 0}, 200ms);
    for (int i = 0; i < 100 && pid_ > 0; ++i) {
      if (c.command({"PING"}).ok()) {
        up_ = true;
        break;
      }
      std::this_thread::sleep_for(50ms);
    }
  }
  ~RedisServer() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int st = 0;
      ::waitpid(pid_, &st, 0);
    }
  }
  bool up() const { return up_; }
  std::string url() const { return "redis://127.0.0.1:" + std::to_string(port_); }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  bool up_ = false;
};

#define SKIP_WITHOUT_REDIS()                                                                  \
  if (!std::filesystem::exists(kRedisServer))                                                 \
    GTEST_SKIP() << kRedisServer << " is not installed (Debian redis-server; "                \
                 << "deploy/install-deps.sh installs it): the Redis job store is not tested"; \
  RedisServer redis;                                                                          \
  ASSERT_TRUE(redis.up()) << "redis-server did not start"

nlohmann::json poll_until_finished(httplib::Client& c, const std::string& location,
                                   std::chrono::seconds timeout = 20s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  nlohmann::json j;
  while (std::chrono::steady_clock::now() < end) {
    auto r = c.Get(location.c_str());
    if (!r || r->status != 200) return nullptr;
    j = nlohmann::json::parse(r->body, nullptr, false);
    const std::string s = j.value("status", "");
    if (s != "queued" && s != "running") return j;
    std::this_thread::sleep_for(20ms);
  }
  return j;
}

TEST(JobCodec, RequestsOutputsAndProblemsRoundTrip) {
  sv::SwatchRequest q;
  q.upload.kind = swatchd::api::Upload::Kind::Glb;
  q.upload.document = std::string("glTF\0\x02", 6);
  q.upload.resources["tex/a.png"] = "\x89PNG";
  q.params = {{"ior", "1.5,2"}, {"size", "32"}};
  q.environment_bytes = "#?RADIANCE";
  auto back = sv::decode_job_request(sv::encode_job_request(q));
  ASSERT_TRUE(back);
  EXPECT_EQ(back->upload.kind, q.upload.kind);
  EXPECT_EQ(back->upload.document, q.upload.document);
  EXPECT_EQ(back->upload.resources, q.upload.resources);
  EXPECT_EQ(back->params, q.params);
  EXPECT_EQ(back->environment_bytes, q.environment_bytes);
  const std::string bytes = sv::encode_job_request(q);
  EXPECT_FALSE(sv::decode_job_request(bytes.substr(0, bytes.size() - 1)));

  sv::JobOutput o{"PNGBYTES", "image/png", {{"ETag", "\"abc\""}}};
  auto out = sv::decode_job_output(sv::encode_job_output(o));
  ASSERT_TRUE(out);
  EXPECT_EQ(out->body, o.body);
  EXPECT_EQ(out->headers, o.headers);
  auto e = swatchd::api::make_error(swatchd::api::ErrorCode::InvalidGltf, "roughness", "", "/m");
  auto p = sv::decode_job_problem(sv::encode_job_problem(e));
  ASSERT_TRUE(p);
  EXPECT_EQ(p->code, e.code);
  EXPECT_EQ(p->pointer, "/m");
  EXPECT_FALSE(sv::decode_job_problem(sv::encode_job_output(o)));
}

TEST(RedisUrl, TheFormIsRedisHostPortDb) {
  auto a = sv::parse_redis_url("redis://127.0.0.1:6380/2");
  ASSERT_TRUE(a);
  EXPECT_EQ(a->host, "127.0.0.1");
  EXPECT_EQ(a->port, 6380);
  EXPECT_EQ(a->db, 2);
  EXPECT_EQ(sv::parse_redis_url("redis://cache")->port, 6379);
  for (const char* bad :
       {"http://x", "redis://", "redis://x:0", "redis://x:99999", "redis://x/16", "redis://u:p@x"})
    EXPECT_FALSE(sv::parse_redis_url(bad)) << bad;
}

TEST(RedisJobs, TwoServersShareTheJobs) {
  SKIP_WITHOUT_REDIS();
  sv::HttpConfig http;
  http.redis_url = redis.url();
  sv::ServiceConfig service;
  service.limits.result_cache_bytes = 0;
  RunningServer a(http, service), b(http, service);
  auto ca = a.client(), cb = b.client();
  auto submitted = ca->Post("/v1/jobs?size=32&ior=1.0,1.5", kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  const auto done = poll_until_finished(*cb, location);
  ASSERT_EQ(done.value("status", ""), "done") << done;
  EXPECT_EQ(done["progress"]["done"], 2);
  auto result = cb->Get((location + "/result").c_str());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  auto direct = cb->Post("/v1/swatches?size=32&ior=1.0,1.5", kRed, "model/gltf+json");
  ASSERT_TRUE(direct);
  EXPECT_EQ(result->body, direct->body);
  EXPECT_EQ(result->get_header_value("ETag"), direct->get_header_value("ETag"));
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  // The job in 2 parts (one per swatch: its progress), /v1/swatches in one.
  EXPECT_EQ(a.renderer().completed() + b.renderer().completed(), 3);

  // Both job threads (one per server) held by blocked renders: a third job stays queued in
  // Redis, is cancelled from the other server, and never runs.
  a.renderer().block();
  b.renderer().block();
  for (const char* size : {"16", "17"}) {
    auto r = ca->Post((std::string("/v1/jobs?size=") + size).c_str(), kRed, "model/gltf+json");
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 202);
  }
  // 3 renders so far (the job's 2 parts, /v1/swatches' 1), and now one each.
  for (int i = 0; i < 500 && a.renderer().entered() + b.renderer().entered() < 5; ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(a.renderer().entered() + b.renderer().entered(), 5);
  auto queued = ca->Post("/v1/jobs?size=18", kRed, "model/gltf+json");
  ASSERT_TRUE(queued);
  ASSERT_EQ(queued->status, 202);
  const std::string q = queued->get_header_value("Location");
  EXPECT_EQ(nlohmann::json::parse(cb->Get(q.c_str())->body).value("status", ""), "queued");
  EXPECT_EQ(cb->Delete(q.c_str())->status, 204);
  EXPECT_EQ(nlohmann::json::parse(ca->Get(q.c_str())->body).value("status", ""), "cancelled");
  a.renderer().unblock();
  b.renderer().unblock();
  std::this_thread::sleep_for(200ms);
  EXPECT_EQ(a.renderer().entered() + b.renderer().entered(), 5) << "the cancelled job ran";
  auto unknown = cb->Get("/v1/jobs/0123456789abcdef0123456789abcdef");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
}

TEST(RedisJobs, TwoServeProcessesShareTheJobs) {
  SKIP_WITHOUT_REDIS();
  const std::vector<std::pair<std::string, std::string>> env = {{"SWATCHD_REDIS_URL", redis.url()}};
  ServeProcess one({"--workers", "1", "--job-threads", "1"}, env);
  ServeProcess two({"--workers", "1", "--job-threads", "1"}, env);
  ASSERT_GT(one.wait_for_port(), 0) << one.log();
  ASSERT_GT(two.wait_for_port(), 0) << two.log();
  ASSERT_TRUE(one.wait_ready()) << one.log();
  ASSERT_TRUE(two.wait_ready()) << two.log();
  auto submitted =
      one.client()->Post("/v1/jobs?size=32", swatchd::testkit::kRedGltf, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  const auto done = poll_until_finished(*two.client(), location, 120s);
  ASSERT_EQ(done.value("status", ""), "done") << done << one.log() << two.log();
  auto result = two.client()->Get((location + "/result").c_str());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  auto direct =
      two.client()->Post("/v1/swatches?size=32", swatchd::testkit::kRedGltf, "model/gltf+json");
  ASSERT_TRUE(direct);
  EXPECT_EQ(result->get_header_value("ETag"), direct->get_header_value("ETag"));
  EXPECT_EQ(result->body, direct->body);
}

TEST(RedisJobs, ProgressIsInTheHashWhileTheJobRuns) {
  SKIP_WITHOUT_REDIS();
  sv::HttpConfig http;
  http.redis_url = redis.url();
  sv::ServiceConfig service;
  service.limits.result_cache_bytes = 0;
  RunningServer a(http, service), b(http, service);
  // Either server's job thread may take it: both hold their second render.
  a.renderer().hold_from(2);
  b.renderer().hold_from(2);
  auto submitted = a.client()->Post("/v1/jobs?size=16&ior=1.0,1.5,2.0", kRed, "model/gltf+json");
  ASSERT_TRUE(submitted);
  ASSERT_EQ(submitted->status, 202) << submitted->body;
  const std::string location = submitted->get_header_value("Location");
  for (int i = 0; i < 500 && a.renderer().entered() + b.renderer().entered() < 2; ++i)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(a.renderer().entered() + b.renderer().entered(), 2);
  const auto mid = nlohmann::json::parse(b.client()->Get(location.c_str())->body);
  EXPECT_EQ(mid.value("status", ""), "running") << mid;
  EXPECT_EQ(mid["progress"]["done"], 1) << mid;
  EXPECT_EQ(mid["progress"]["total"], 3) << mid;
  a.renderer().unblock();
  b.renderer().unblock();
  const auto done = poll_until_finished(*b.client(), location);
  ASSERT_EQ(done.value("status", ""), "done") << done;
  EXPECT_EQ(done["progress"]["done"], 3);
  EXPECT_EQ(done["progress"]["total"], 3);
}

TEST(RedisJobs, TheStoreIsBoundedInBytes) {
  SKIP_WITHOUT_REDIS();
  sv::HttpConfig http;
  http.redis_url = redis.url();
  http.jobs.max_bytes = 6000;
  sv::ServiceConfig service;
  service.limits.result_cache_bytes = 0;
  RunningServer a(http, service);
  auto c = a.client();
  // 4000 bytes of upload (the glTF padded with spaces): one fits the 6000 bytes, two do not.
  const std::string big = std::string(kRed) + std::string(4000, ' ');
  a.renderer().block();
  auto first = c->Post("/v1/jobs?size=16", big, "model/gltf+json");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 202) << first->body;
  ASSERT_TRUE(a.renderer().wait_entered(1));
  auto refused = c->Post("/v1/jobs?size=17", big, "model/gltf+json");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503) << refused->body;
  EXPECT_EQ(refused->get_header_value("Content-Type"), "application/problem+json");
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  const auto problem = nlohmann::json::parse(refused->body, nullptr, false);
  EXPECT_EQ(problem.value("code", ""), "busy") << refused->body;
  EXPECT_NE(problem.value("detail", "").find("SWATCHD_MAX_JOB_BYTES"), std::string::npos)
      << refused->body;
  EXPECT_NE(problem.value("detail", "").find("6000 bytes"), std::string::npos) << refused->body;
  // A small job still fits beside the big one.
  auto small = c->Post("/v1/jobs?size=18", kRed, "model/gltf+json");
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 202) << small->body;
  // Once the big one has run, its upload is released and only its (small) result is held.
  a.renderer().unblock();
  ASSERT_EQ(poll_until_finished(*c, first->get_header_value("Location")).value("status", ""),
            "done");
  ASSERT_EQ(poll_until_finished(*c, small->get_header_value("Location")).value("status", ""),
            "done");
  sv::RedisClient direct(*sv::parse_redis_url(redis.url()));
  auto held = direct.command({"GET", "swatchd:jobs:bytes"});
  ASSERT_EQ(held.type, sv::RedisReply::Type::String);
  EXPECT_LT(std::stoll(held.str), 2000) << "the uploads' bytes are still counted";
  auto again = c->Post("/v1/jobs?size=19", big, "model/gltf+json");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 202) << again->body;
}

// The flags of a replica in the kill tests: one job thread, a short lease, and renders that wait
// 3 s in the worker (SWATCHD_FAULT=slow) so that the test can kill the replica mid-render.
std::vector<std::pair<std::string, std::string>> replica_env(const RedisServer& redis) {
  return {{"SWATCHD_REDIS_URL", redis.url()},
          {"SWATCHD_FAULT", "slow"},
          {"SWATCHD_JOB_LEASE_MS", "1000"}};
}
const std::vector<std::string> kReplicaFlags = {"--workers", "1", "--job-threads", "1"};

// Polls until the job's status is `status` (or the timeout), with a start time other than
// `not_started` when given (a claim by another replica): the last document seen.
nlohmann::json poll_until(httplib::Client& c, const std::string& location,
                          const std::string& status, const std::string& not_started = "",
                          std::chrono::seconds timeout = 60s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  nlohmann::json j;
  while (std::chrono::steady_clock::now() < end) {
    auto r = c.Get(location.c_str());
    if (r && r->status == 200) {
      j = nlohmann::json::parse(r->body, nullptr, false);
      if (j.value("status", "") == status &&
          (not_started.empty() || j.value("started", "") != not_started))
        return j;
    }
    std::this_thread::sleep_for(20ms);
  }
  return j;
}

// SIGKILL, then reap: true when it died of the signal.
bool kill_replica(ServeProcess& p) {
  ::kill(p.pid(), SIGKILL);
  const int st = p.wait_exit(10s);
  return st != -1 && WIFSIGNALED(st) && WTERMSIG(st) == SIGKILL;
}

TEST(RedisJobs, AJobWhoseReplicaIsKilledMidRenderIsFinishedByAnother) {
  SKIP_WITHOUT_REDIS();
  std::string location;
  {
    ServeProcess one(kReplicaFlags, replica_env(redis));
    ASSERT_GT(one.wait_for_port(), 0) << one.log();
    ASSERT_TRUE(one.wait_ready()) << one.log();
    auto submitted = one.client()->Post("/v1/jobs?size=32&ior=1.0,1.5", swatchd::testkit::kRedGltf,
                                        "model/gltf+json");
    ASSERT_TRUE(submitted);
    ASSERT_EQ(submitted->status, 202) << submitted->body;
    location = submitted->get_header_value("Location");
    const auto running = poll_until(*one.client(), location, "running");
    ASSERT_EQ(running.value("status", ""), "running") << running << one.log();
    ASSERT_TRUE(kill_replica(one)) << "the replica did not die of SIGKILL";
  }
  // No replica is left: the job still says running until its lease runs out, never lost.
  ServeProcess two(kReplicaFlags, replica_env(redis));
  ASSERT_GT(two.wait_for_port(), 0) << two.log();
  ASSERT_TRUE(two.wait_ready()) << two.log();
  const auto done = poll_until_finished(*two.client(), location, 120s);
  ASSERT_EQ(done.value("status", ""), "done") << done << two.log();
  EXPECT_EQ(done["progress"]["done"], 2);
  EXPECT_NE(two.log().find("queued again"), std::string::npos) << two.log();
  auto result = two.client()->Get((location + "/result").c_str());
  ASSERT_TRUE(result);
  ASSERT_EQ(result->status, 200) << result->body;
  EXPECT_EQ(result->get_header_value("Content-Type"), "image/png");
  auto direct = two.client()->Post("/v1/swatches?size=32&ior=1.0,1.5", swatchd::testkit::kRedGltf,
                                   "model/gltf+json");
  ASSERT_TRUE(direct);
  ASSERT_EQ(direct->status, 200) << direct->body;
  EXPECT_EQ(result->body, direct->body);
}

TEST(RedisJobs, AJobThatLosesTwoReplicasFailsWithAProblem) {
  SKIP_WITHOUT_REDIS();
  std::string location;
  std::string first_start;  // the first replica's claim, still in the job until its lease lapses
  for (int life = 0; life < 2; ++life) {
    ServeProcess replica(kReplicaFlags, replica_env(redis));
    ASSERT_GT(replica.wait_for_port(), 0) << replica.log();
    if (life == 0) {
      ASSERT_TRUE(replica.wait_ready()) << replica.log();
      auto submitted =
          replica.client()->Post("/v1/jobs?size=32", swatchd::testkit::kRedGltf, "model/gltf+json");
      ASSERT_TRUE(submitted);
      ASSERT_EQ(submitted->status, 202) << submitted->body;
      location = submitted->get_header_value("Location");
    }
    // The second replica takes the job the first one lost (its lease ran out), and dies too. It
    // may claim the job before its own /readyz says 200 (its worker is still starting), so the
    // test watches the job from the moment the port is open: a render lasts kSlowRenderMs.
    const auto running = poll_until(*replica.client(), location, "running", first_start);
    ASSERT_EQ(running.value("status", ""), "running") << running << replica.log();
    first_start = running.value("started", "");
    if (life == 1) {
      ASSERT_NE(replica.log().find("queued again"), std::string::npos) << replica.log();
    }
    ASSERT_TRUE(kill_replica(replica));
  }
  ServeProcess last(kReplicaFlags, replica_env(redis));
  ASSERT_GT(last.wait_for_port(), 0) << last.log();
  const auto failed = poll_until_finished(*last.client(), location, 60s);
  ASSERT_EQ(failed.value("status", ""), "failed") << failed << last.log();
  EXPECT_EQ(failed["problem"].value("code", ""), "worker_crashed") << failed;
  EXPECT_NE(failed["problem"].value("detail", "").find("lease"), std::string::npos) << failed;
  auto result = last.client()->Get((location + "/result").c_str());
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 500) << result->body;
  EXPECT_EQ(result->get_header_value("Content-Type"), "application/problem+json");
}

TEST(RedisJobs, ServeRefusesToStartWhenRedisIsDown) {
  ServeProcess serve({"--workers", "1"},
                     {{"SWATCHD_REDIS_URL", "redis://127.0.0.1:" + std::to_string(free_port())}});
  const int status = serve.wait_exit(30s);
  ASSERT_NE(status, -1);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status;
  EXPECT_NE(serve.log().find("cannot reach Redis"), std::string::npos) << serve.log();
}

}  // namespace
