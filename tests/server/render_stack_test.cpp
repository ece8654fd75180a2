// How `serve` sizes its render workers from the CPUs it may use (server/render_stack).
#include "server/render_stack.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace {

using swatchd::server::size_workers;
using swatchd::server::worker_memory_mb;

TEST(RenderStack, WorkersTimesThreadsMatchTheCpusAndNeverFallBelowTwoLanes) {
  for (int cpus = 1; cpus <= 32; ++cpus) {
    const auto s = size_workers(cpus, 0);
    EXPECT_GE(s.workers, 2) << cpus;  // a preview keeps a lane while a long render runs
    EXPECT_LE(s.workers, 4) << cpus;
    EXPECT_GE(s.threads_per_worker, 1) << cpus;
    if (cpus >= 2) {
      EXPECT_LE(s.workers * s.threads_per_worker, cpus) << cpus;        // no oversubscription
      EXPECT_GT(s.workers * (s.threads_per_worker + 1), cpus) << cpus;  // nor idle CPUs
    }
  }
  EXPECT_EQ(size_workers(2, 0).threads_per_worker, 1);
  EXPECT_EQ(size_workers(8, 0).workers, 4);
  EXPECT_EQ(size_workers(8, 0).threads_per_worker, 2);
}

TEST(RenderStack, AnExplicitWorkerCountIsKeptAndSplitsTheCpus) {
  EXPECT_EQ(size_workers(8, 1).workers, 1);
  EXPECT_EQ(size_workers(8, 1).threads_per_worker, 8);
  EXPECT_EQ(size_workers(2, 6).workers, 6);
  EXPECT_EQ(size_workers(2, 6).threads_per_worker, 1);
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
