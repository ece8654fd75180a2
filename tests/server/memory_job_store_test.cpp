// MemoryJobStore (server/memory_job_store.cpp) over a runner the test controls: states from
// queued to done with the runner's exact answer, failures keep their problem, cancel while
// queued or running, the count and byte bounds answer busy, the TTL forgets finished jobs, and
// ids are 128-bit hex, never repeated.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <set>
#include <string>
#include <thread>

#include "server/memory_job_store.hpp"

namespace {

namespace sv = swatchd::server;
using namespace std::chrono_literals;
using swatchd::api::ErrorCode;

// A runner that blocks until released, then answers with the request's document as the body
// (or an error when the document is "fail").
class GatedRunner {
 public:
  swatchd::api::Expected<sv::SwatchResponse> run(const sv::SwatchRequest& r) {
    {
      std::unique_lock lock(mu_);
      ++entered_;
      cv_.notify_all();
      cv_.wait(lock, [&] { return open_; });
    }
    if (r.upload.document == "fail")
      return swatchd::api::make_error(ErrorCode::InvalidGltf, "the glTF is broken", "", "/x");
    sv::SwatchResponse resp;
    resp.body = "image:" + r.upload.document;
    resp.content_type = "image/png";
    resp.headers = {{"Swatch-Grid-Rows", "1"}};
    resp.stats.swatches = 3;
    return resp;
  }
  void open() {
    std::lock_guard lock(mu_);
    open_ = true;
    cv_.notify_all();
  }
  void wait_entered(int n) {
    std::unique_lock lock(mu_);
    cv_.wait_for(lock, 10s, [&] { return entered_ >= n; });
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool open_ = false;
  int entered_ = 0;
};

sv::SwatchRequest request(const std::string& doc) {
  sv::SwatchRequest r;
  r.upload.document = doc;
  return r;
}

sv::JobState wait_for(sv::JobStore& store, const std::string& id, sv::JobStatus status) {
  const auto end = std::chrono::steady_clock::now() + 10s;
  for (;;) {
    auto s = store.state(id);
    if ((s && s->status == status) || std::chrono::steady_clock::now() > end)
      return s.value_or(sv::JobState{});
    std::this_thread::sleep_for(2ms);
  }
}

TEST(MemoryJobStore, AJobGoesFromQueuedToDoneWithTheRunnersExactAnswer) {
  GatedRunner runner;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, {});
  auto id = store.submit(request("a"));
  ASSERT_TRUE(id.ok());
  runner.wait_entered(1);
  EXPECT_EQ(store.state(*id)->status, sv::JobStatus::Running);
  EXPECT_FALSE(store.result(*id)) << "no result before it is done";
  runner.open();
  const auto s = wait_for(store, *id, sv::JobStatus::Done);
  EXPECT_EQ(s.status, sv::JobStatus::Done);
  EXPECT_EQ(s.swatches_done, 3);
  EXPECT_EQ(s.swatches_total, 3);
  EXPECT_LE(s.created, s.started);
  EXPECT_LE(s.started, s.finished);
  const auto out = store.result(*id);
  ASSERT_TRUE(out);
  EXPECT_EQ(out->body, "image:a");
  EXPECT_EQ(out->content_type, "image/png");
  EXPECT_EQ(out->headers.size(), 1u);
}

TEST(MemoryJobStore, TheStateShowsTheProgressTheRunnerTells) {
  GatedRunner runner;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress& progress) {
        progress(0, 3);
        progress(1, 3);
        return runner.run(r);
      },
      {});
  auto id = store.submit(request("a"));
  ASSERT_TRUE(id.ok());
  runner.wait_entered(1);
  const auto mid = store.state(*id);
  ASSERT_TRUE(mid);
  EXPECT_EQ(mid->status, sv::JobStatus::Running);
  EXPECT_EQ(mid->swatches_done, 1);
  EXPECT_EQ(mid->swatches_total, 3);
  runner.open();
  const auto done = wait_for(store, *id, sv::JobStatus::Done);
  EXPECT_EQ(done.swatches_done, 3);
  EXPECT_EQ(done.swatches_total, 3);
}

TEST(MemoryJobStore, AFailedJobKeepsItsProblem) {
  GatedRunner runner;
  runner.open();
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, {});
  auto id = store.submit(request("fail"));
  ASSERT_TRUE(id.ok());
  const auto s = wait_for(store, *id, sv::JobStatus::Failed);
  ASSERT_EQ(s.status, sv::JobStatus::Failed);
  ASSERT_TRUE(s.problem);
  EXPECT_EQ(s.problem->code, ErrorCode::InvalidGltf);
  EXPECT_EQ(s.problem->pointer, "/x");
  EXPECT_FALSE(store.result(*id));
}

TEST(MemoryJobStore, CancelEndsAQueuedJobAtOnceAndARunningOneWithoutItsResult) {
  GatedRunner runner;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, {});
  auto running = store.submit(request("a"));
  runner.wait_entered(1);
  auto queued = store.submit(request("b"));
  ASSERT_TRUE(running.ok() && queued.ok());
  EXPECT_TRUE(store.cancel(*queued));
  EXPECT_EQ(store.state(*queued)->status, sv::JobStatus::Cancelled);
  EXPECT_TRUE(store.cancel(*running));
  runner.open();
  EXPECT_EQ(wait_for(store, *running, sv::JobStatus::Cancelled).status, sv::JobStatus::Cancelled);
  EXPECT_FALSE(store.result(*running));
  EXPECT_FALSE(store.cancel("00000000000000000000000000000000"));
}

TEST(MemoryJobStore, CountAndByteBoundsAnswerBusy) {
  GatedRunner runner;
  sv::MemoryJobStoreConfig c;
  c.max_jobs = 2;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, c);
  ASSERT_TRUE(store.submit(request("a")).ok());
  ASSERT_TRUE(store.submit(request("b")).ok());
  auto third = store.submit(request("c"));
  ASSERT_FALSE(third.ok());
  EXPECT_EQ(third.error().code, ErrorCode::Busy);
  EXPECT_NE(third.error().detail.find("2 jobs"), std::string::npos) << third.error().detail;
  runner.open();

  GatedRunner small_runner;
  sv::MemoryJobStoreConfig b;
  b.max_bytes = 10;
  sv::MemoryJobStore small(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return small_runner.run(r); },
      b);
  auto big = small.submit(request(std::string(11, 'x')));
  ASSERT_FALSE(big.ok());
  EXPECT_EQ(big.error().code, ErrorCode::Busy);
  small_runner.open();
}

TEST(MemoryJobStore, FinishedJobsAreForgottenAfterTheTtl) {
  GatedRunner runner;
  runner.open();
  sv::MemoryJobStoreConfig c;
  c.ttl = 0s;
  c.max_jobs = 1;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, c);
  auto id = store.submit(request("a"));
  ASSERT_TRUE(id.ok());
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (store.state(*id) && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(store.state(*id)) << "a finished job outlived a TTL of 0";
  // It no longer counts against the bound of one job.
  EXPECT_TRUE(store.submit(request("b")).ok());
}

TEST(MemoryJobStore, IdsAre128BitHexAndNeverRepeat) {
  GatedRunner runner;
  runner.open();
  sv::MemoryJobStoreConfig c;
  c.max_jobs = 200;
  sv::MemoryJobStore store(
      [&](const sv::SwatchRequest& r, const sv::RenderProgress&) { return runner.run(r); }, c);
  std::set<std::string> ids;
  for (int i = 0; i < 100; ++i) {
    auto id = store.submit(request("x"));
    ASSERT_TRUE(id.ok());
    ASSERT_EQ(id->size(), 32u);
    EXPECT_EQ(id->find_first_not_of("0123456789abcdef"), std::string::npos) << *id;
    ids.insert(*id);
  }
  EXPECT_EQ(ids.size(), 100u);
}

}  // namespace
