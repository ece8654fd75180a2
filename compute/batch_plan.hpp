// How a batch of swatch jobs becomes dispatches, as plain C++ (no Vulkan; unit-tested in
// tests/compute/batch_plan_test.cpp): jobs grouped by shader variant and cut into chunks that
// fit one dispatch's limits, the loop bounds that keep each dispatch under lavapipe's loop cap,
// and the Monte Carlo sample schedule (batches, and rounds of bounded dispatches).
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

}  // namespace swatchd::compute
