// `swatchd serve` as a real process: renders go through the scheduler to worker processes (the
// HTTP process never loads the Vulkan driver), /readyz asks the pool, and SIGTERM drains: /readyz
// and new renders turn 503 at once, the render in flight finishes within the grace, exit 0.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <future>
#include <sstream>
#include <string>

#include "serve_process.hpp"

namespace {

using namespace std::chrono_literals;
using swatchd::testkit::kRedGltf;
using swatchd::testkit::ServeProcess;

// A render of about 3 s on lavapipe here (2 cores, loaded): one Monte Carlo swatch.
constexpr const char* kSlowQuery = "/v1/swatches?size=64&integrator=monte-carlo&samples=256";

std::string maps_of(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/maps");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

httplib::Result post(const ServeProcess& s, const std::string& target) {
  return s.client()->Post(target.c_str(), kRedGltf, "model/gltf+json");
}

TEST(ServeProcess, RendersInAWorkerAndTheHttpProcessLoadsNoVulkanDriver) {
  ServeProcess serve({"--workers", "1"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto r = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->get_header_value("Content-Type"), "image/png");
  EXPECT_NE(serve.log().find("(1 render workers,"), std::string::npos) << serve.log();
  const std::string maps = maps_of(serve.pid());
  ASSERT_FALSE(maps.empty());
  EXPECT_EQ(maps.find("libvulkan"), std::string::npos) << "the HTTP process mapped Vulkan";
}

TEST(ServeProcess, SigtermTurnsReadyzAndNewRendersTo503AndFinishesTheRenderInFlight) {
  ServeProcess serve({"--workers", "1", "--drain-grace-ms", "60000"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  std::this_thread::sleep_for(500ms);  // the render is in the worker now
  ASSERT_EQ(slow.wait_for(0s), std::future_status::timeout) << "the slow render was not slow";
  ASSERT_EQ(::kill(serve.pid(), SIGTERM), 0);
  std::this_thread::sleep_for(100ms);
  auto ready = serve.client(5)->Get("/readyz");
  ASSERT_TRUE(ready);
  EXPECT_EQ(ready->status, 503);
  auto refused = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 503);
  EXPECT_NE(refused->body.find("\"not_ready\""), std::string::npos) << refused->body;
  EXPECT_FALSE(refused->get_header_value("Retry-After").empty());
  EXPECT_EQ(serve.wait_exit(0ms), -1) << "exited with a render in flight";
  auto done = slow.get();
  ASSERT_TRUE(done) << "the render in flight got no answer";
  EXPECT_EQ(done->status, 200) << done->body;
  const int status = serve.wait_exit(30s);
  ASSERT_NE(status, -1) << "still running after the drain";
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << serve.log();
}

TEST(ServeProcess, SigtermPastTheGraceAnswersTheRenderInFlight503AndExitsZero) {
  ServeProcess serve({"--workers", "1", "--drain-grace-ms", "300"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  std::this_thread::sleep_for(500ms);
  ASSERT_EQ(slow.wait_for(0s), std::future_status::timeout) << "the slow render was not slow";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(serve.pid(), SIGTERM), 0);
  auto cut = slow.get();
  ASSERT_TRUE(cut) << "the render in flight got no answer";
  EXPECT_EQ(cut->status, 503) << cut->body;
  EXPECT_NE(cut->body.find("drain grace"), std::string::npos) << cut->body;
  EXPECT_FALSE(cut->get_header_value("Retry-After").empty());
  const int status = serve.wait_exit(10s);
  ASSERT_NE(status, -1) << "still running after the grace";
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << status << serve.log();
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The deadline cuts the render in its worker (SIGKILL: a dispatch cannot be cancelled); the
// answer comes at the deadline, and the other worker renders the next request at once.
TEST(ServeProcess, TimeoutMsEndsASlowRenderWith503DeadlineExceededAtTheDeadline) {
  ServeProcess serve({"--workers", "2"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_workers(2)) << serve.log();
  ASSERT_EQ(post(serve, "/v1/swatches?size=32")->status, 200);  // warm
  const auto t0 = std::chrono::steady_clock::now();
  auto r = post(serve, std::string(kSlowQuery) + "&timeout_ms=400");
  const double ms = ms_since(t0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"deadline_exceeded\""), std::string::npos) << r->body;
  EXPECT_FALSE(r->get_header_value("Retry-After").empty());
  EXPECT_GE(ms, 400);
  // 100 ms is the target (WorkerPool.ASpinningWorkerIsFreedWithin100MsOfTheDeadline measures
  // the pool alone); this end-to-end bound leaves room for HTTP on a loaded 2-core machine.
  EXPECT_LT(ms, 400 + 400) << "answered " << ms - 400 << " ms after the deadline";
  std::printf("timeout_ms=400: answered after %.0f ms\n", ms);
  const auto t1 = std::chrono::steady_clock::now();
  auto next = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(next);
  EXPECT_EQ(next->status, 200) << next->body;
  std::printf("next preview: %.0f ms after the deadline's answer\n", ms_since(t1));
}

TEST(ServeProcess, TimeoutMsIsCappedByTheServersRenderDeadline) {
  ServeProcess serve({"--workers", "2", "--render-deadline-ms", "300"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  const auto t0 = std::chrono::steady_clock::now();
  auto r = post(serve, std::string(kSlowQuery) + "&timeout_ms=3600000");
  const double ms = ms_since(t0);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"deadline_exceeded\""), std::string::npos) << r->body;
  EXPECT_LT(ms, 300 + 2000) << "the cap of 300 ms was not applied";
}

TEST(ServeProcess, ABusyQueueAnswers503WithTheSchedulersRetryAfter) {
  ServeProcess serve({"--workers", "1", "--max-queued", "0"});
  ASSERT_GT(serve.wait_for_port(), 0) << serve.log();
  ASSERT_TRUE(serve.wait_ready()) << serve.log();
  auto slow = std::async(std::launch::async, [&] { return post(serve, kSlowQuery); });
  std::this_thread::sleep_for(500ms);
  auto r = post(serve, "/v1/swatches?size=32");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503) << r->body;
  EXPECT_NE(r->body.find("\"busy\""), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("drain time"), std::string::npos) << r->body;
  const std::string retry = r->get_header_value("Retry-After");
  ASSERT_FALSE(retry.empty());
  EXPECT_GE(std::atoi(retry.c_str()), 1);
  EXPECT_EQ(r->get_header_value_count("Retry-After"), 1u);
  ASSERT_TRUE(slow.get());
}

}  // namespace
