#include "compute/batch_plan.hpp"

#include <algorithm>

namespace swatchd::compute {
namespace {

constexpr std::uint32_t kMaxBatch = 64;                 // samples per QMC batch (a power of two)
constexpr std::uint32_t kMaxSamplesPerDispatch = 1024;  // a shader loop bound

}  // namespace

std::size_t jobs_per_chunk(std::size_t pixels, std::size_t bytes_per_pixel, std::size_t max_bytes,
                           std::size_t max_jobs) {
  const std::size_t fit = max_bytes / std::max<std::size_t>(1, pixels * bytes_per_pixel);
  return std::max<std::size_t>(1, std::min(fit, max_jobs));
}

BatchPlan plan_batch(const std::vector<Defines>& job_features, std::size_t per_chunk) {
  const std::size_t n = job_features.size();
  per_chunk = std::max<std::size_t>(1, per_chunk);
  BatchPlan plan;
  plan.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) plan.order[i] = i;
  std::stable_sort(plan.order.begin(), plan.order.end(),
                   [&](std::size_t a, std::size_t b) { return job_features[a] < job_features[b]; });
  for (std::size_t first = 0; first < n;) {
    ChunkSpan c;
    c.first = first;
    c.features = job_features[plan.order[first]];
    c.count = 1;
    while (c.count < per_chunk && first + c.count < n &&
           job_features[plan.order[first + c.count]] == c.features)
      ++c.count;
    first += c.count;
    plan.chunks.push_back(std::move(c));
  }
  return plan;
}

std::vector<std::string> distinct_sorted(std::vector<std::string> keys) {
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  return keys;
}

Defines kernel_defines(api::Model model, const ChunkSpan& chunk) {
  Defines d = chunk.features;
  d[model == api::Model::Physical ? "MODEL_PHYSICAL" : "MODEL_GLTF"] = "1";
  return d;
}

int split_sum_paths(int requested, int aa, int bounces) {
  int paths = 1;
  while (paths < 64 && paths * 2 <= requested &&
         std::uint64_t(paths) * 2 * aa * aa * bounces <= kLoopNestBudget)
    paths *= 2;
  return paths;
}

SampleSchedule plan_samples(int requested_samples, int bounces) {
  SampleSchedule s;
  const std::uint32_t requested = std::uint32_t(std::clamp(requested_samples, 1, 1 << 20));
  while (s.batch < kMaxBatch && s.batch * 2 <= requested) s.batch *= 2;
  s.total = (requested + s.batch - 1) / s.batch * s.batch;
  s.max_per_dispatch = std::uint32_t(std::min<std::uint64_t>(
      kMaxSamplesPerDispatch, kLoopNestBudget / std::uint64_t(std::max(bounces, 1))));
  return s;
}

std::uint32_t round_samples(const SampleSchedule& s, std::uint32_t done, std::uint64_t chunk_pixels,
                            std::uint64_t work_budget) {
  std::uint32_t step = 1;
  while (step * 2 <= s.max_per_dispatch && std::uint64_t(step) * 2 * chunk_pixels <= work_budget &&
         step * 2 <= s.total - done)
    step *= 2;
  if (step > s.batch) step = step / s.batch * s.batch;
  return step;
}

}  // namespace swatchd::compute
