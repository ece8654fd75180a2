#include "compute/batch_plan.hpp"

#include <algorithm>
#include <array>
#include <cmath>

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

SegmentPlan plan_segments(int size, int width, int per_group, bool classify) {
  size = std::max(size, 1);
  width = std::max(width, 1);
  per_group = std::max(per_group, 1);
  // scene.glsl's constants, as coverage.glsl's pixel_coverage() uses them (in float there:
  // the margins below are far wider than its rounding, about 1e-4 px at these distances).
  const double tan_half_fov = 0.26794919243112270, tan_silhouette = 0.25819888974716113;
  const double silhouette = 0.5 * size * tan_silhouette / tan_half_fov, half = 0.5 * size;
  // Squared distances from the image centre, compared with the squared bounds: the nearest
  // and farthest pixel centres of a segment are at its ends, or (nearest) in the column through
  // the centre.
  const double outside = (silhouette + 0.71) * (silhouette + 0.71);
  const double inside = silhouette > 1.0 ? (silhouette - 1.0) * (silhouette - 1.0) : -1.0;
  std::array<std::vector<std::uint32_t>, 3> classes;
  for (int y = 0; y < size; ++y) {
    const double dy = y + 0.5 - half;
    for (int x0 = 0; x0 < size; x0 += width) {
      SegmentClass kind = SegmentClass::Edge;
      if (classify) {
        const double a = x0 + 0.5 - half, b = std::min(x0 + width, size) - 0.5 - half;
        const double near_x = a <= 0 && b >= 0 ? 0.0 : std::min(std::abs(a), std::abs(b));
        const double far_x = std::max(std::abs(a), std::abs(b));
        if (near_x * near_x + dy * dy >= outside)
          kind = SegmentClass::Outside;
        else if (far_x * far_x + dy * dy <= inside)
          kind = SegmentClass::Inside;
      }
      classes[std::size_t(kind)].push_back(segment_code(std::uint32_t(x0), std::uint32_t(y)));
    }
  }
  SegmentPlan plan;
  const std::uint32_t padding = segment_code(std::uint32_t(size), 0);
  for (std::size_t k = 0; k < classes.size(); ++k) {
    if (classes[k].empty()) continue;
    SegmentRun run{SegmentClass(k), std::uint32_t(plan.codes.size()), 0};
    plan.codes.insert(plan.codes.end(), classes[k].begin(), classes[k].end());
    while ((plan.codes.size() - run.first) % std::size_t(per_group) != 0)
      plan.codes.push_back(padding);
    run.count = std::uint32_t(plan.codes.size() - run.first);
    plan.runs.push_back(run);
  }
  while (plan.codes.size() % 4 != 0) plan.codes.push_back(padding);
  return plan;
}

}  // namespace swatchd::compute
