// compute/batch_plan: variant grouping, chunking and the dispatch work bounds, without Vulkan.
#include "compute/batch_plan.hpp"

#include <gtest/gtest.h>

#include <set>

namespace swatchd::compute {
namespace {

Defines variant(const std::string& feature) {
  return feature.empty() ? Defines{} : Defines{{feature, "1"}};
}

// Every position of `order` lies in exactly one chunk, chunks are contiguous and in order.
void expect_chunks_cover(const BatchPlan& plan) {
  std::size_t next = 0;
  for (const ChunkSpan& c : plan.chunks) {
    EXPECT_EQ(c.first, next);
    EXPECT_GE(c.count, 1u);
    next += c.count;
  }
  EXPECT_EQ(next, plan.order.size());
}

TEST(BatchPlan, GroupsJobsByVariantKeepingRequestOrderWithin) {
  const std::vector<Defines> jobs = {variant("FEATURE_SHEEN"), variant(""),
                                     variant("FEATURE_SHEEN"), variant("FEATURE_CLEARCOAT"),
                                     variant("")};
  const BatchPlan plan = plan_batch(jobs, 64);
  expect_chunks_cover(plan);
  ASSERT_EQ(plan.chunks.size(), 3u);
  for (const ChunkSpan& c : plan.chunks)
    for (std::size_t j = 0; j < c.count; ++j) EXPECT_EQ(jobs[plan.order[c.first + j]], c.features);
  // Within a variant, jobs keep their request order (the sort is stable).
  for (std::size_t i = 1; i < plan.order.size(); ++i) {
    if (jobs[plan.order[i]] == jobs[plan.order[i - 1]]) {
      EXPECT_LT(plan.order[i - 1], plan.order[i]);
    }
  }
  std::set<std::size_t> seen(plan.order.begin(), plan.order.end());
  EXPECT_EQ(seen.size(), jobs.size());
}

TEST(BatchPlan, CutsAVariantIntoChunksOfAtMostTheLimit) {
  const std::vector<Defines> jobs(10, variant("FEATURE_SHEEN"));
  const BatchPlan plan = plan_batch(jobs, 4);
  expect_chunks_cover(plan);
  ASSERT_EQ(plan.chunks.size(), 3u);
  EXPECT_EQ(plan.chunks[0].count, 4u);
  EXPECT_EQ(plan.chunks[1].count, 4u);
  EXPECT_EQ(plan.chunks[2].count, 2u);
}

TEST(BatchPlan, AChunkLimitOfZeroStillPlansOneJobPerChunk) {
  const BatchPlan plan = plan_batch(std::vector<Defines>(3), 0);
  expect_chunks_cover(plan);
  EXPECT_EQ(plan.chunks.size(), 3u);
}

TEST(BatchPlan, JobsPerChunkFitTheBufferRangeAndTheWorkgroupCount) {
  const std::size_t pixels = 256 * 256;
  // 64 MiB at 16 bytes per pixel holds 64 swatches of 256^2; at 40 bytes, 25.
  EXPECT_EQ(jobs_per_chunk(pixels, 16, kMaxDispatchBytes, 65535), 64u);
  EXPECT_EQ(jobs_per_chunk(pixels, 40, kMaxDispatchBytes, 65535), 25u);
  EXPECT_EQ(jobs_per_chunk(pixels, 16, kMaxDispatchBytes, 8), 8u);
  // A swatch larger than the range still gets a chunk of its own.
  EXPECT_EQ(jobs_per_chunk(2048 * 2048, 40, kMaxDispatchBytes, 65535), 1u);
}

TEST(BatchPlan, DistinctSortedDropsRepeats) {
  EXPECT_EQ(distinct_sorted({"b", "", "a", "b", ""}), (std::vector<std::string>{"", "a", "b"}));
}

TEST(BatchPlan, KernelDefinesAddTheModelToTheFeatures) {
  const ChunkSpan c{0, 1, variant("FEATURE_SHEEN")};
  EXPECT_EQ(kernel_defines(api::Model::Physical, c),
            (Defines{{"FEATURE_SHEEN", "1"}, {"MODEL_PHYSICAL", "1"}}));
  EXPECT_EQ(kernel_defines(api::Model::Gltf, c),
            (Defines{{"FEATURE_SHEEN", "1"}, {"MODEL_GLTF", "1"}}));
}

TEST(SplitSumPaths, APowerOfTwoWithinTheRequestAndTheLoopBudget) {
  EXPECT_EQ(split_sum_paths(16, 1, 8), 16);
  EXPECT_EQ(split_sum_paths(17, 1, 8), 16);
  EXPECT_EQ(split_sum_paths(1000, 1, 8), 64);  // at most 64
  EXPECT_EQ(split_sum_paths(0, 1, 8), 1);
  for (int aa : {1, 4, 8})
    for (int bounces : {1, 16, 256}) {
      const int p = split_sum_paths(64, aa, bounces);
      EXPECT_EQ(p & (p - 1), 0) << p;
      EXPECT_TRUE(p == 1 || std::uint64_t(p) * aa * aa * bounces <= kLoopNestBudget)
          << aa << " " << bounces;
    }
}

TEST(SampleSchedule, TotalIsAWholeNumberOfPowerOfTwoBatches) {
  for (int requested : {1, 2, 3, 16, 63, 64, 65, 1000, 1024}) {
    const SampleSchedule s = plan_samples(requested, 4);
    EXPECT_EQ(s.batch & (s.batch - 1), 0u) << requested;
    EXPECT_LE(s.batch, 64u);
    EXPECT_LE(s.batch, std::uint32_t(requested));
    EXPECT_EQ(s.total % s.batch, 0u) << requested;
    EXPECT_GE(s.total, std::uint32_t(requested));
    EXPECT_LT(s.total, std::uint32_t(requested) + s.batch);
  }
  EXPECT_EQ(plan_samples(1000, 4).total, 1024u);
  EXPECT_EQ(plan_samples(3, 4).batch, 2u);
  EXPECT_EQ(plan_samples(3, 4).total, 4u);
}

TEST(SampleSchedule, SamplesPerDispatchStayWithinTheLoopBudget) {
  EXPECT_EQ(plan_samples(1024, 1).max_per_dispatch, 1024u);
  EXPECT_EQ(plan_samples(1024, 256).max_per_dispatch, kLoopNestBudget / 256);
}

TEST(SampleSchedule, RoundsAddUpToTheTotalAndNeverSplitABatchAcrossDispatchesUnevenly) {
  for (std::uint64_t chunk_pixels : {std::uint64_t(16 * 16), std::uint64_t(64) * 256 * 256}) {
    for (int requested : {1, 5, 64, 100, 1024}) {
      const SampleSchedule s = plan_samples(requested, 8);
      const std::uint64_t budget = 8u << 20;
      std::uint32_t done = 0;
      int rounds = 0;
      while (done < s.total && rounds < 100000) {
        const std::uint32_t step = round_samples(s, done, chunk_pixels, budget);
        ASSERT_GE(step, 1u);
        EXPECT_LE(step, s.max_per_dispatch);
        EXPECT_TRUE(step == 1 || step * chunk_pixels <= budget);
        // A step divides the batch or is a whole number of batches: batches close in a dispatch.
        EXPECT_TRUE(s.batch % step == 0 || step % s.batch == 0) << step << " " << s.batch;
        done += step;
        ++rounds;
      }
      EXPECT_EQ(done, s.total) << requested;
    }
  }
}

}  // namespace
}  // namespace swatchd::compute
