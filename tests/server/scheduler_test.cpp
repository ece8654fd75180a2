// The scheduler over an in-process backend: admission by cost, the bounded queue and its
// Retry-After, deadlines while queued, the short lane beside long renders, and dynamic batching
// (with the real renderer: every coalesced response byte-identical to rendering it alone).
#include <chrono>
#include <cmath>
#include <future>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "fake_renderer.hpp"
#include "server/cost_model.hpp"
#include "server/scheduler.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

// Renders with `renderer` on the calling runner thread; a first material named "sleep:MS"
// makes the dispatch take that long (bounded by the deadline). Records every dispatch's size.
class InProcessBackend final : public server::RenderBackend {
 public:
  InProcessBackend(compute::Renderer& r, int workers) : renderer_(r), workers_(workers) {}
  api::Expected<compute::RenderResult> render(const compute::RenderBatch& b,
                                              server::Clock::time_point deadline) override {
    {
      std::lock_guard lock(mutex_);
      sizes_.push_back(int(b.jobs.size()));
    }
    const std::string& name = b.jobs.front().material.name;
    if (name.rfind("sleep:", 0) == 0) {
      const auto until = std::min(
          deadline, server::Clock::now() + std::chrono::milliseconds(std::stoi(name.substr(6))));
      std::this_thread::sleep_until(until);
      if (until == deadline) return api::make_error(api::ErrorCode::DeadlineExceeded, "late");
    }
    return renderer_.render(b);
  }
  int workers() const override { return workers_; }
  std::vector<int> sizes() const {
    std::lock_guard lock(mutex_);
    return sizes_;
  }

 private:
  compute::Renderer& renderer_;
  const int workers_;
  mutable std::mutex mutex_;
  std::vector<int> sizes_;
};

compute::RenderBatch preview(const std::string& name, int size = 64) {
  compute::RenderBatch b;
  api::Material m;
  m.name = name;
  m.base_color = {0.2f, 0.4f, 0.6f, 1};
  b.jobs.push_back({m, 1.5});
  b.settings.size = size;
  return b;
}

compute::RenderBatch reference(const std::string& name, int size = 256) {
  compute::RenderBatch b = preview(name, size);
  b.settings.quality = *api::quality_preset("reference");
  return b;
}

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 10s) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return pred();
}

TEST(CostModel, GrowsWithPixelsSamplesAndFeatures) {
  const double small = server::estimate_cost(preview("a", 128)).ms;
  const double big = server::estimate_cost(preview("a", 1024)).ms;
  EXPECT_GT(big, small * 10);
  EXPECT_GT(server::estimate_cost(reference("a")).ms,
            server::estimate_cost(preview("a", 256)).ms * 100);
  auto glass = preview("g", 256);
  glass.jobs[0].material.transmission = 1;
  glass.jobs[0].material.roughness = 0.3f;
  EXPECT_GT(server::estimate_cost(glass).ms, server::estimate_cost(preview("a", 256)).ms);
  auto two = preview("a", 256);
  two.jobs.push_back(two.jobs[0]);
  EXPECT_GT(server::estimate_cost(two).ms, server::estimate_cost(preview("a", 256)).ms);
}

TEST(Scheduler, RefusesARequestOverTheBudgetNamingEstimateBudgetAndOption) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 1);
  server::SchedulerConfig c;
  c.budget_ms = 1000;
  server::Scheduler s(backend, fake, c);
  auto r = s.render(reference("slow", 512));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::LimitExceeded);
  EXPECT_EQ(api::http_status(r.error().code), 422);
  EXPECT_NE(r.error().detail.find("estimated at"), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find("budget of 1.00 s"), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find("SWATCHD_RENDER_BUDGET_MS"), std::string::npos);
  EXPECT_TRUE(backend.sizes().empty());  // refused before any work
  EXPECT_TRUE(s.render(preview("cheap")).ok());
}

TEST(Scheduler, AFullQueueIs503WithRetryAfterFromTheEstimatedDrainTime) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 1);
  server::SchedulerConfig c;
  c.max_queued = 1;
  server::Scheduler s(backend, fake, c);
  const auto running = reference("sleep:1500", 512);
  const auto queued = reference("q", 512);
  auto a = std::async(std::launch::async, [&] { return s.render(running); });
  ASSERT_TRUE(eventually([&] { return s.stats().running == 1; }));
  auto b = std::async(std::launch::async, [&] { return s.render(queued); });
  ASSERT_TRUE(eventually([&] { return s.stats().queued == 1; }));
  auto r = s.render(preview("third"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::Busy);
  const double drain = server::estimate_cost(running).ms + server::estimate_cost(queued).ms;
  EXPECT_EQ(r.error().retry_after_s, int(std::ceil(drain / 1000)));
  EXPECT_GT(r.error().retry_after_s, 1);
  EXPECT_NE(r.error().detail.find("drain time"), std::string::npos) << r.error().detail;
  EXPECT_TRUE(a.get().ok());
  EXPECT_TRUE(b.get().ok());
}

TEST(Scheduler, ARequestWhoseDeadlinePassesInTheQueueIsAnsweredAtTheDeadline) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 1);
  server::Scheduler s(backend, fake, {});
  auto a = std::async(std::launch::async, [&] { return s.render(preview("sleep:1000")); });
  ASSERT_TRUE(eventually([&] { return s.stats().running == 1; }));
  const auto deadline = server::Clock::now() + 100ms;
  auto r = s.render(preview("late"), deadline);
  EXPECT_LT(server::Clock::now() - deadline, 50ms);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::DeadlineExceeded);
  EXPECT_EQ(api::http_status(r.error().code), 503);
  EXPECT_EQ(s.stats().expired_queued, 1);
  EXPECT_TRUE(a.get().ok());
  EXPECT_EQ(backend.sizes().size(), 1u);  // the expired request never ran
}

TEST(Scheduler, ShortRequestsRunBesideLongRendersNotBehindThem) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 2);
  server::Scheduler s(backend, fake, {});
  std::vector<std::future<api::Expected<compute::RenderResult>>> longs;
  for (int i = 0; i < 3; ++i)
    longs.push_back(
        std::async(std::launch::async, [&] { return s.render(reference("sleep:800")); }));
  ASSERT_TRUE(eventually([&] { return s.stats().running == 1 && s.stats().queued == 2; }));
  for (int i = 0; i < 5; ++i) {
    const auto t0 = server::Clock::now();
    ASSERT_TRUE(s.render(preview("short")).ok());
    EXPECT_LT(server::Clock::now() - t0, 200ms) << "short request " << i;
  }
  EXPECT_EQ(s.stats().running, 1);  // the long lane kept to its one worker
  for (auto& f : longs) EXPECT_TRUE(f.get().ok());
}

TEST(Scheduler, LongRendersStillProgressUnderAStreamOfShortOnes) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 2);
  server::Scheduler s(backend, fake, {});
  std::atomic<bool> stop{false};
  std::thread shorts([&] {
    while (!stop) (void)s.render(preview("sleep:5"));
  });
  const auto t0 = server::Clock::now();
  EXPECT_TRUE(s.render(reference("sleep:100")).ok());
  EXPECT_TRUE(s.render(reference("sleep:100")).ok());
  EXPECT_LT(server::Clock::now() - t0, 2s);
  stop = true;
  shorts.join();
}

TEST(Scheduler, CoalescesConcurrentCompatibleRequestsIntoOneDispatch) {
  testkit::FakeRenderer fake;
  InProcessBackend backend(fake, 1);
  server::SchedulerConfig c;
  c.batch_window = 50ms;
  server::Scheduler s(backend, fake, c);
  auto first = std::async(std::launch::async, [&] { return s.render(preview("sleep:300")); });
  ASSERT_TRUE(eventually([&] { return s.stats().running == 1; }));
  std::vector<compute::RenderBatch> batches;
  for (int i = 0; i < 4; ++i) {
    batches.push_back(preview("m" + std::to_string(i)));
    batches.back().jobs[0].material.base_color = {0.1f * i, 0.5f, 0.2f, 1};
  }
  batches.push_back(preview("other size", 32));  // not compatible: its own dispatch
  std::vector<std::future<api::Expected<compute::RenderResult>>> pending;
  for (const auto& b : batches)
    pending.push_back(std::async(std::launch::async, [&] { return s.render(b); }));
  for (std::size_t i = 0; i < pending.size(); ++i) {
    auto r = pending[i].get();
    ASSERT_TRUE(r.ok()) << r.error().detail;
    auto alone = fake.render(batches[i]);
    ASSERT_EQ(r->display.size(), 1u);
    EXPECT_EQ(r->display[0].rgba, alone->display[0].rgba) << i;
  }
  EXPECT_TRUE(first.get().ok());
  const auto sizes = backend.sizes();
  EXPECT_EQ(sizes.size(), 3u);  // the first, the four together, the other size
  EXPECT_NE(std::find(sizes.begin(), sizes.end(), 4), sizes.end());
  EXPECT_EQ(s.stats().coalesced, 3);
}

TEST(Scheduler, NeverCoalescesMonteCarloOrTransmission) {
  auto a = preview("a");
  auto b = preview("b");
  EXPECT_TRUE(server::batches_compatible(a, b));
  auto glass = preview("g");
  glass.jobs[0].material.transmission = 0.5f;
  EXPECT_FALSE(server::batches_compatible(a, glass));
  EXPECT_FALSE(server::batches_compatible(reference("r"), reference("s")));
  auto other_tonemap = preview("t");
  other_tonemap.settings.tonemap = api::Tonemap::Aces;
  EXPECT_FALSE(server::batches_compatible(a, other_tonemap));
}

// ---- the real renderer -----------------------------------------------------------------------

TEST(SchedulerVulkan, CoalescedResponsesAreByteIdenticalToRenderingEachAlone) {
  auto renderer = compute::create_vulkan_renderer({});
  ASSERT_TRUE(renderer.ok()) << renderer.error().detail;
  InProcessBackend backend(**renderer, 1);
  server::SchedulerConfig c;
  c.batch_window = 200ms;
  server::Scheduler s(backend, **renderer, c);
  std::vector<compute::RenderBatch> batches(4);
  for (int i = 0; i < 4; ++i) {
    auto& b = batches[i];
    b.settings.size = 48;
    api::Material m;
    m.base_color = {0.9f, 0.2f + 0.2f * i, 0.1f, 1};
    m.metallic = i % 2 ? 1.0f : 0.0f;
    m.roughness = 0.2f * i;
    if (i == 1) m.clearcoat = 1;  // another variant inside the merged batch
    b.jobs.push_back({m, 1.2 + 0.3 * i});
    if (i >= 2) {  // a texture each: indices are remapped in the merged batch
      compute::TextureImage t;
      t.width = t.height = 2;
      t.rgba = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
      t.rgba[0] = std::uint8_t(100 * i);
      t.srgb = true;
      b.textures.push_back(t);
      b.jobs[0].material.texture(api::TextureSlot::BaseColor).texture = 0;
    }
  }
  // Hold the one worker so that the four queue up and go together.
  auto hold = std::async(std::launch::async, [&] { return s.render(preview("sleep:400", 48)); });
  ASSERT_TRUE(eventually([&] { return s.stats().running == 1; }));
  std::vector<std::future<api::Expected<compute::RenderResult>>> pending;
  for (const auto& b : batches)
    pending.push_back(std::async(std::launch::async, [&] { return s.render(b); }));
  std::vector<api::Expected<compute::RenderResult>> results;
  for (auto& p : pending) results.push_back(p.get());
  ASSERT_TRUE(hold.get().ok());
  EXPECT_EQ(s.stats().coalesced, 3);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(results[i].ok()) << results[i].error().detail;
    auto alone = (*renderer)->render(batches[i]);
    ASSERT_TRUE(alone.ok());
    EXPECT_EQ(results[i]->display[0].rgba, alone->display[0].rgba) << "request " << i;
    EXPECT_EQ(results[i]->job_variants, alone->job_variants) << "request " << i;
  }
}

}  // namespace
