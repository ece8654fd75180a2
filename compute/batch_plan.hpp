// How a batch of swatch jobs becomes dispatches, as plain C++ (no Vulkan; unit-tested in
// tests/compute/batch_plan_test.cpp): jobs grouped by shader variant and cut into chunks that
// fit one dispatch's limits, the loop bounds that keep each dispatch under lavapipe's loop cap,
// the split-sum kernel's segments of pixels by class, and the Monte Carlo sample schedule
// (batches, and rounds of bounded dispatches).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "compute/renderer.hpp"
#include "compute/shader_compiler.hpp"

namespace swatchd::compute {

// llvmpipe ends a loop nest after 65,535 iterations of its inner loops in all (docs/threats.md,
// T13): the sample, anti-aliasing and interior-bounce loops of one invocation stay below this.
inline constexpr std::uint64_t kLoopNestBudget = 60000;
// Bytes per output buffer of one dispatch (lavapipe's storage buffer range is 128 MiB).
inline constexpr std::size_t kMaxDispatchBytes = 64u << 20;

// A contiguous run of jobs in variant-sorted order, rendered by one dispatch.
struct ChunkSpan {
  std::size_t first = 0, count = 0;  // positions in BatchPlan::order
  Defines features;                  // the variant of every job in the chunk
};

struct BatchPlan {
  std::vector<std::size_t> order;  // order[i]: the job at sorted position i
  std::vector<ChunkSpan> chunks;   // cover `order` in order, one variant each
};

// The jobs one dispatch may render: as many as `max_bytes` holds at `bytes_per_pixel` per
// pixel of `pixels`, at most `max_jobs` (the workgroup count along z), and at least one.
std::size_t jobs_per_chunk(std::size_t pixels, std::size_t bytes_per_pixel, std::size_t max_bytes,
                           std::size_t max_jobs);

// Groups the jobs by variant (stable: request order within a variant), then cuts each group
// into chunks of at most `per_chunk` jobs.
BatchPlan plan_batch(const std::vector<Defines>& job_features, std::size_t per_chunk);

// The distinct entries of `keys`, sorted.
std::vector<std::string> distinct_sorted(std::vector<std::string> keys);

// The shader defines of a chunk's kernel: its feature set and the model.
Defines kernel_defines(api::Model model, const ChunkSpan& chunk);

// Split sum: paths per rough transmissive point, a power of two <= 64 and <= `requested`,
// with paths x aa^2 x bounces within the loop-nest budget.
int split_sum_paths(int requested, int aa, int bounces);

// Monte Carlo: samples come in randomised-QMC batches of `batch` (a power of two <= 64); the
// total is a whole number of batches, and no dispatch takes more than `max_per_dispatch`.
struct SampleSchedule {
  std::uint32_t batch = 1, total = 1, max_per_dispatch = 1;
};
SampleSchedule plan_samples(int requested, int bounces);

// The samples of the next round, `done` of them taken: the largest power of two within
// max_per_dispatch, within `work_budget` pixel-samples for the largest chunk (`chunk_pixels`),
// and within what is left. It divides the batch or is a whole number of batches, so batches
// close inside a dispatch.
std::uint32_t round_samples(const SampleSchedule& s, std::uint32_t done, std::uint64_t chunk_pixels,
                            std::uint64_t work_budget);

// swatch.comp's segments: rows of `width` pixels (one lavapipe SIMD vector), which the split-sum
// kernel shades in classes (its SEGMENTS constant), so that a vector runs only the code its
// pixels need (lavapipe runs both sides of a branch, masked). With analytic coverage
// (`classify`), by the coverage the kernel computes at the pixel centres, with margins: Outside,
// covered exactly 0 at every pixel (centre at least silhouette + 0.71 px from the image centre:
// a pixel half a diagonal, 0.707, beyond the silhouette is still covered);
// Inside, exactly 1 and the camera ray well inside the silhouette (at most silhouette - 1 px);
// Edge, the rest. Without (supersampling), every segment is Edge.
enum class SegmentClass : std::int32_t { Edge = 0, Outside = 1, Inside = 2 };
// A segment's code, as swatch.comp decodes it: (y << 16) | its first pixel's x. The padding
// code starts at x = size: its invocations write nothing.
inline constexpr std::uint32_t segment_code(std::uint32_t x, std::uint32_t y) {
  return (y << 16) | x;
}
// The segments of one class: codes[first, first + count); count is a whole number of
// `per_group` (workgroups of per_group segments), padded with the padding code.
struct SegmentRun {
  SegmentClass kind = SegmentClass::Edge;
  std::uint32_t first = 0, count = 0;
};
struct SegmentPlan {
  std::vector<std::uint32_t> codes;  // a multiple of 4 (one RGBA32F texel holds 4)
  std::vector<SegmentRun> runs;      // the classes that have segments: Edge, Outside, Inside
};
// `size` <= 65535 (x and y fit 16 bits).
SegmentPlan plan_segments(int size, int width, int per_group, bool classify);

}  // namespace swatchd::compute
