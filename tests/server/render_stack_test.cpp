// How `serve` sizes its render workers from the CPUs it may use (server/render_stack).
#include "server/render_stack.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using swatchd::server::size_workers;
using swatchd::server::worker_memory_mb;

// Each worker's lavapipe may use every CPU: a lone request renders on all of them (one 256²
// preview: p50 33 -> 17 ms on 2 CPUs), and when every worker is busy they share the CPUs at the
// same throughput (docs/performance.md, "Threads per worker").
TEST(RenderStack, EveryWorkerMayUseEveryCpuAndThereAreAtLeastTwoLanes) {
  for (int cpus = 1; cpus <= 32; ++cpus) {
    const auto s = size_workers(cpus, 0);
    EXPECT_GE(s.workers, 2) << cpus;  // a preview keeps a lane while a long render runs
    EXPECT_LE(s.workers, 4) << cpus;
    EXPECT_EQ(s.threads_per_worker, cpus) << cpus;
  }
  EXPECT_EQ(size_workers(2, 0).workers, 2);
  EXPECT_EQ(size_workers(8, 0).workers, 4);
  EXPECT_EQ(size_workers(0, 0).threads_per_worker, 1);  // an unknown count plans for one CPU
}

TEST(RenderStack, AnExplicitWorkerCountIsKeptAndEachUsesEveryCpu) {
  EXPECT_EQ(size_workers(8, 1).workers, 1);
  EXPECT_EQ(size_workers(8, 1).threads_per_worker, 8);
  EXPECT_EQ(size_workers(2, 6).workers, 6);
  EXPECT_EQ(size_workers(2, 6).threads_per_worker, 2);
}

TEST(RenderStack, AWorkersMemoryCapIsTheSmallerOfTheFlagAndItsShareOfTheContainer) {
  swatchd::server::RenderStackConfig c;
  c.worker_memory_mb = 4096;
  EXPECT_EQ(worker_memory_mb(c, 2), 4096u);  // no container limit: the flag
  c.container_memory_bytes = std::uint64_t(2048) << 20;
  EXPECT_EQ(worker_memory_mb(c, 2), 768u);  // the share, under the flag
  EXPECT_EQ(worker_memory_mb(c, 1), 1536u);
  c.worker_memory_mb = 500;
  EXPECT_EQ(worker_memory_mb(c, 2), 500u);  // a lower flag wins
  c.worker_memory_mb = 0;
  EXPECT_EQ(worker_memory_mb(c, 2), 768u);  // "no cap" still stays inside the container
}

}  // namespace
