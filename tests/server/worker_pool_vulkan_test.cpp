// The worker pool over the real renderer (`swatchd worker`, lavapipe): images identical to
// rendering in-process, and the faults SWATCHD_FAULT injects inside compute/ (device creation,
// buffer allocation, shader compilation) answered as errors, never as a dead service.
#include <chrono>
#include <string>
#include <thread>

#include <gtest/gtest.h>

#include "compute/renderer.hpp"
#include "server/worker_pool.hpp"
#include "tests/support/build_paths.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

server::WorkerPoolConfig real_config(const std::string& fault = {}) {
  server::WorkerPoolConfig c;
  c.command = {swatchd::test::swatchd_binary(), "worker"};
  c.workers = 1;
  c.render_deadline = 120s;
  c.startup_timeout = 120s;
  c.restart_backoff_max = 2s;
  if (!fault.empty()) c.environment = {{"SWATCHD_FAULT", fault}};
  return c;
}

compute::RenderBatch plain_batch() {
  compute::RenderBatch b;
  api::Material gold;
  gold.base_color = {1, 0.77f, 0.34f, 1};
  gold.metallic = 1;
  gold.roughness = 0.3f;
  api::Material glass;
  glass.metallic = 0;
  glass.roughness = 0.05f;
  b.jobs = {{gold, 1.5}, {glass, 1.33}};
  b.settings.size = 64;
  b.settings.want_linear = true;
  return b;
}

TEST(WorkerPoolVulkan, RendersBitIdenticalToTheRendererInProcess) {
  server::WorkerPoolRenderer pool(real_config());
  auto local = compute::create_vulkan_renderer({});
  ASSERT_TRUE(local.ok()) << local.error().detail;
  ASSERT_TRUE(pool.wait_ready(120s));
  EXPECT_EQ(pool.device_info().device_name, (*local)->device_info().device_name);
  const auto batch = plain_batch();
  auto remote = pool.render(batch);
  ASSERT_TRUE(remote.ok()) << remote.error().detail;
  auto here = (*local)->render(batch);
  ASSERT_TRUE(here.ok()) << here.error().detail;
  ASSERT_EQ(remote->display.size(), 2u);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(remote->display[i].rgba, here->display[i].rgba) << "swatch " << i;
    EXPECT_EQ(remote->linear[i].rgba, here->linear[i].rgba) << "swatch " << i;
  }
  EXPECT_EQ(remote->job_variants, here->job_variants);
  // The worker's kernels stay compiled: a second render of the same variants compiles nothing.
  auto again = pool.render(batch);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->variants_compiled, 0);
}

TEST(WorkerPoolVulkan, DeviceCreationFailingLeavesThePoolNotReady) {
  server::WorkerPoolRenderer pool(real_config("device"));
  const auto t0 = std::chrono::steady_clock::now();
  while (pool.stats().start_failures == 0 && std::chrono::steady_clock::now() - t0 < 60s)
    std::this_thread::sleep_for(10ms);
  EXPECT_FALSE(pool.ready());
  auto r = pool.render(plain_batch());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::NotReady);
  EXPECT_NE(r.error().detail.find("SWATCHD_FAULT=device"), std::string::npos) << r.error().detail;
}

TEST(WorkerPoolVulkan, ABufferAllocationFailingFailsTheRequestNotTheWorker) {
  server::WorkerPoolRenderer pool(real_config("alloc"));
  ASSERT_TRUE(pool.wait_ready(120s));
  const auto pids = pool.worker_pids();
  auto r = pool.render(plain_batch());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::RenderFailed);
  EXPECT_NE(r.error().detail.find("allocating a buffer"), std::string::npos) << r.error().detail;
  EXPECT_TRUE(pool.ready());
  EXPECT_EQ(pool.worker_pids(), pids);
  EXPECT_EQ(pool.stats().crashed, 0);
}

TEST(WorkerPoolVulkan, AShaderFailingToCompileFailsTheRequestNotTheWorker) {
  server::WorkerPoolRenderer pool(real_config("shader"));
  ASSERT_TRUE(pool.wait_ready(120s));
  auto r = pool.render(plain_batch());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, api::ErrorCode::RenderFailed);
  EXPECT_NE(r.error().detail.find("failed to compile"), std::string::npos) << r.error().detail;
  EXPECT_NE(r.error().detail.find("SWATCHD_FAULT"), std::string::npos) << r.error().detail;
  EXPECT_TRUE(pool.ready());
  EXPECT_EQ(pool.stats().crashed, 0);
}

}  // namespace
