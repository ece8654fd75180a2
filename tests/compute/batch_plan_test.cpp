// compute/batch_plan: variant grouping, chunking and the dispatch work bounds, without Vulkan.
#include "compute/batch_plan.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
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

// swatch.comp's analytic coverage of a pixel, in float as the kernel computes it
// (coverage.glsl's pixel_coverage with scene.glsl's constants): covered, and the distance of the
// pixel's centre from the image centre over the silhouette's radius.
struct FloatCoverage {
  float covered, dist, silhouette;
};
FloatCoverage float_coverage(int x, int y, int size) {
  const float fsize = float(size);
  const float silhouette = 0.5f * fsize * 0.25819888974716113f / 0.26794919243112270f;
  const float dx = float(x) + 0.5f - 0.5f * fsize, dy = float(y) + 0.5f - 0.5f * fsize;
  const float dist = std::sqrt(dx * dx + dy * dy);
  return {std::clamp(silhouette - dist + 0.5f, 0.0f, 1.0f), dist, silhouette};
}

// Every pixel is in exactly one segment; padding starts at x = size; each run is a whole number
// of workgroups; an Outside segment's pixels are covered exactly 0 and an Inside one's exactly
// 1, with the centre well inside the silhouette, as the kernel will compute them.
TEST(SegmentPlan, CoversEveryPixelOnceAndClassesMatchTheKernelsCoverage) {
  for (int size : {1, 7, 16, 100, 255, 256, 257, 512}) {
    for (bool classify : {true, false}) {
      const SegmentPlan plan = plan_segments(size, 8, 8, classify);
      EXPECT_EQ(plan.codes.size() % 4, 0u);
      std::vector<int> seen(std::size_t(size) * size, 0);
      std::map<SegmentClass, int> segments;
      std::uint32_t next = 0;
      for (const SegmentRun& run : plan.runs) {
        EXPECT_EQ(run.first, next);
        EXPECT_EQ(run.count % 8, 0u);
        EXPECT_GT(run.count, 0u);
        next = run.first + run.count;
        if (!classify) {
          EXPECT_EQ(run.kind, SegmentClass::Edge);
        }
        for (std::uint32_t i = run.first; i < run.first + run.count; ++i) {
          const int x0 = int(plan.codes[i] & 0xffffu), y = int(plan.codes[i] >> 16);
          if (x0 >= size) {
            EXPECT_EQ(x0, size);
            continue;
          }
          ++segments[run.kind];
          for (int x = x0; x < std::min(x0 + 8, size); ++x) {
            ++seen[std::size_t(y) * size + x];
            const FloatCoverage c = float_coverage(x, y, size);
            if (run.kind == SegmentClass::Outside) {
              EXPECT_EQ(c.covered, 0.0f) << x << " " << y;
            }
            if (run.kind == SegmentClass::Inside) {
              EXPECT_EQ(c.covered, 1.0f) << x << " " << y;
              EXPECT_LE(c.dist, c.silhouette - 0.9f) << x << " " << y;
            }
          }
        }
      }
      EXPECT_LE(next, plan.codes.size());
      for (int v : seen) ASSERT_EQ(v, 1) << size;
      if (size == 256 && classify) {
        // The sphere covers 73% of the pixels: most segments are one or the other.
        const int all = size * size / 8;
        EXPECT_GT(segments[SegmentClass::Outside], all / 5) << size;
        EXPECT_GT(segments[SegmentClass::Inside], all * 6 / 10) << size;
        EXPECT_LT(segments[SegmentClass::Edge], all / 10) << size;
      }
    }
  }
}

}  // namespace
}  // namespace swatchd::compute
