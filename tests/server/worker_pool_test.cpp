// The worker pool with real processes over the fake renderer (tests/server/fake_worker.cpp, no
// GPU): renders equal the in-process ones, and a worker that is killed, stopped, crashes, grows
// past its memory limit or cannot start costs only its own request.
#include <signal.h>

#include <chrono>
#include <future>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "fake_renderer.hpp"
#include "server/worker_pool.hpp"
#include "tests/support/build_paths.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

server::WorkerPoolConfig fake_config(int workers = 1) {
  server::WorkerPoolConfig c;
  c.command = {swatchd::test::fake_worker_binary(), "worker"};
  c.workers = workers;
  c.render_deadline = 20s;
  c.startup_timeout = 20s;
  c.restart_backoff_max = 1s;
  return c;
}

compute::RenderBatch batch_named(const std::string& name, int size = 32) {
  compute::RenderBatch b;
  api::Material m;
  m.name = name;
  m.base_color = {0.8f, 0.2f, 0.1f, 1};
  b.jobs.push_back({m, 1.5});
  b.settings.size = size;
  return b;
}

// Polls until `pred` holds or the timeout passes.
template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return pred();
}

TEST(WorkerPool, RendersInAWorkerExactlyAsInProcess) {
  server::WorkerPoolRenderer pool(fake_config());
  ASSERT_TRUE(pool.wait_ready(20s));
  EXPECT_EQ(pool.device_info().device_name, "fake renderer");
  EXPECT_EQ(pool.builtin_environments(), (std::vector<std::string>{"studio", "neutral", "white"}));
  compute::RenderBatch batch = batch_named("plain", 48);
  batch.jobs.push_back(batch.jobs.front());
  batch.jobs.back().material.base_color = {0, 0.5f, 1, 1};
  batch.settings.want_linear = true;
  auto remote = pool.render(batch);
  ASSERT_TRUE(remote.ok()) << remote.error().detail;
  testkit::FakeRenderer local;
  auto here = local.render(batch);
  ASSERT_EQ(remote->display.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(remote->display[i].rgba, here->display[i].rgba);
    EXPECT_EQ(remote->linear[i].rgba, here->linear[i].rgba);
  }
}

TEST(WorkerPool, KeepsOneWorkerAcrossRequests) {
  server::WorkerPoolRenderer pool(fake_config());
  ASSERT_TRUE(pool.wait_ready(20s));
  const auto pids = pool.worker_pids();
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(pool.render(batch_named("plain")).ok());
  EXPECT_EQ(pool.worker_pids(), pids);
  EXPECT_EQ(pool.stats().spawned, 1);
}

TEST(WorkerPool, AWorkerKilledMidRenderAnswersWorkerCrashedAndIsReplaced) {
  server::WorkerPoolRenderer pool(fake_config());
  ASSERT_TRUE(pool.wait_ready(20s));
  auto pending =
      std::async(std::launch::async, [&] { return pool.render(batch_named("sleep:10000")); });
  ASSERT_TRUE(eventually([&] { return !pool.busy_worker_pids().empty(); }));
  const int victim = pool.busy_worker_pids().front();
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(::kill(victim, SIGKILL), 0);
  auto r = pending.get();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::WorkerCrashed);
  EXPECT_EQ(api::http_status(r.error().code), 500);
  EXPECT_NE(r.error().detail.find("signal 9"), std::string::npos) << r.error().detail;
  // The next request is served by a fresh worker.
  auto next = pool.render(batch_named("plain"));
  ASSERT_TRUE(next.ok()) << next.error().detail;
  EXPECT_NE(pool.worker_pids().front(), victim);
  EXPECT_EQ(pool.stats().crashed, 1);
}

TEST(WorkerPool, AStoppedWorkerIsKilledAtTheDeadlineAndOthersAreUnaffected) {
  server::WorkerPoolRenderer pool(fake_config(2));
  ASSERT_TRUE(eventually([&] { return pool.stats().ready == 2; }, 20s));
  auto hung = std::async(std::launch::async, [&] {
    return pool.render(batch_named("sleep:2000"), server::Clock::now() + 700ms);
  });
  ASSERT_TRUE(eventually([&] { return !pool.busy_worker_pids().empty(); }));
  const int victim = pool.busy_worker_pids().front();
  ASSERT_EQ(::kill(victim, SIGSTOP), 0);  // a hang: it will never answer
  // Meanwhile the other worker serves requests.
  for (int i = 0; i < 3; ++i) {
    auto other = pool.render(batch_named("plain"));
    ASSERT_TRUE(other.ok()) << other.error().detail;
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto r = hung.get();
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::DeadlineExceeded);
  EXPECT_EQ(api::http_status(r.error().code), 503);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_TRUE(eventually([&] { return pool.stats().ready == 2; }, 20s));
  EXPECT_EQ(pool.stats().deadline_kills, 1);
  for (int pid : pool.worker_pids()) EXPECT_NE(pid, victim);
}

TEST(WorkerPool, ASpinningWorkerIsFreedWithin100MsOfTheDeadline) {
  server::WorkerPoolRenderer pool(fake_config());
  ASSERT_TRUE(pool.wait_ready(20s));
  const auto deadline = server::Clock::now() + 300ms;
  auto r = pool.render(batch_named("hang"), deadline);
  EXPECT_LT(server::Clock::now() - deadline, 100ms);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::DeadlineExceeded);
  auto next = pool.render(batch_named("plain"));
  EXPECT_TRUE(next.ok()) << next.error().detail;
}

TEST(WorkerPool, AWorkerThatAbortsAnswersWorkerCrashed) {
  server::WorkerPoolRenderer pool(fake_config());
  ASSERT_TRUE(pool.wait_ready(20s));
  auto r = pool.render(batch_named("crash"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::WorkerCrashed);
  EXPECT_NE(r.error().detail.find("signal 6"), std::string::npos) << r.error().detail;
  EXPECT_TRUE(pool.render(batch_named("plain")).ok());
}

TEST(WorkerPool, AWorkerPastItsMemoryLimitIsKilled) {
  auto config = fake_config();
  config.memory_limit_bytes = 256ull << 20;
  server::WorkerPoolRenderer pool(config);
  ASSERT_TRUE(pool.wait_ready(20s));
  auto small = pool.render(batch_named("grow:16"));
  ASSERT_TRUE(small.ok()) << small.error().detail;
  auto r = pool.render(batch_named("grow:512"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::WorkerMemoryLimit);
  EXPECT_NE(r.error().detail.find("over the limit of 256 MiB"), std::string::npos)
      << r.error().detail;
  EXPECT_NE(r.error().detail.find("SWATCHD_WORKER_MEMORY_MB"), std::string::npos);
  EXPECT_TRUE(pool.render(batch_named("plain")).ok());
  EXPECT_EQ(pool.stats().memory_kills, 1);
}

TEST(WorkerPool, AWorkerThatCannotStartLeavesThePoolNotReadyAndSaysWhy) {
  auto config = fake_config();
  config.environment = {{"SWATCHD_FAKE_WORKER_FAIL", "no device here"}};
  server::WorkerPoolRenderer pool(config);
  ASSERT_TRUE(eventually([&] { return pool.stats().start_failures >= 1; }));
  EXPECT_FALSE(pool.ready());
  auto r = pool.render(batch_named("plain"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::NotReady);
  EXPECT_NE(r.error().detail.find("no device here"), std::string::npos) << r.error().detail;
  // It keeps retrying, with a growing delay.
  EXPECT_TRUE(eventually([&] { return pool.stats().start_failures >= 2; }));
}

TEST(WorkerPool, ACommandThatDoesNotExistIsNotReady) {
  auto config = fake_config();
  config.command = {"/nonexistent/swatchd", "worker"};
  server::WorkerPoolRenderer pool(config);
  ASSERT_TRUE(eventually([&] { return pool.stats().start_failures >= 1; }));
  auto r = pool.render(batch_named("plain"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::NotReady);
}

TEST(WorkerPool, ConcurrentRequestsUseEveryWorker) {
  server::WorkerPoolRenderer pool(fake_config(2));
  ASSERT_TRUE(eventually([&] { return pool.stats().ready == 2; }, 20s));
  const auto t0 = std::chrono::steady_clock::now();
  auto a = std::async(std::launch::async, [&] { return pool.render(batch_named("sleep:500")); });
  auto b = std::async(std::launch::async, [&] { return pool.render(batch_named("sleep:500")); });
  EXPECT_TRUE(a.get().ok());
  EXPECT_TRUE(b.get().ok());
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 950ms);  // side by side, not one after another
}

}  // namespace
