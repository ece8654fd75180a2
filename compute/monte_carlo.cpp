#include "compute/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <tuple>

#include "compute/gpu_encoding.hpp"
#include "compute/lookup_tables.hpp"

namespace swatchd::compute {
namespace {

// Pixel-samples per dispatch, so that no dispatch runs long: lavapipe cannot cancel one
// (docs/threats.md, T13), and a deadline is honoured between dispatches. 32768 pixel-samples
// take about 30-80 ms on 2 cores here (a plain material: 1-2.5 us each, idle to loaded); a
// swatch larger than 181 x 181 takes one sample per pixel per dispatch, the least there is.
constexpr std::uint64_t kWorkPerDispatch = 1u << 15;

struct MonteCarloPush {
  std::int32_t size, job_base, background;
  std::uint32_t seed, first_sample, sample_count, batch;
  std::int32_t bounces;
  std::array<float, 4> env_frame;  // environment_frame(): world -> the map's frame
};

// The accumulation buffers of every chunk, zeroed.
api::Status allocate_accumulators(Device& device, std::size_t pixels, std::size_t real_bytes,
                                  std::vector<Chunk>& chunks) {
  for (Chunk& c : chunks) {
    auto acc = device.create_buffer(c.span.count * pixels * 4 * real_bytes);
    if (!acc) return acc.error();
    auto mom = device.create_buffer(c.span.count * pixels * real_bytes);
    if (!mom) return mom.error();
    auto open = device.create_buffer(c.span.count * pixels * 4 * real_bytes);
    if (!open) return open.error();
    c.accumulator = std::move(*acc);
    c.moments = std::move(*mom);
    c.batch_sum = std::move(*open);
    for (Buffer* b : {c.accumulator.get(), c.moments.get(), c.batch_sum.get()})
      std::memset(b->data(), 0, b->size());
  }
  return api::ok_status();
}

// The standard error of each pixel mean (luminance, from the spread of its n batch means),
// relative to max(mean, 0.05): returns (root mean square over pixels, largest).
template <class Real>
std::pair<double, double> std_errors(const std::vector<Chunk>& chunks, std::size_t pixels,
                                     std::uint32_t n) {
  double sum_sq = 0, worst = 0;
  std::size_t count = 0;
  for (const Chunk& c : chunks) {
    const Real* acc = c.accumulator->as<Real>();
    const Real* mom = c.moments->as<Real>();
    for (std::size_t i = 0; i < c.span.count * pixels; ++i) {
      const double sum = 0.2126 * double(acc[i * 4]) + 0.7152 * double(acc[i * 4 + 1]) +
                         0.0722 * double(acc[i * 4 + 2]);
      const double mean = sum / n;
      const double var = std::max(0.0, (double(mom[i]) - sum * mean) / (n - 1));
      const double e = std::sqrt(var / n) / std::max(mean, 0.05);
      sum_sq += e * e;
      worst = std::max(worst, e);
      ++count;
    }
  }
  return {std::sqrt(sum_sq / double(std::max<std::size_t>(count, 1))), worst};
}

std::pair<double, double> std_errors(bool fp64, const std::vector<Chunk>& chunks,
                                     std::size_t pixels, std::uint32_t batches) {
  return fp64 ? std_errors<double>(chunks, pixels, batches)
              : std_errors<float>(chunks, pixels, batches);
}

// The mean of the batch means is the linear image (premultiplied by coverage). A pixel can come
// out a hair below 0 only through the gltf model's negative residual near N.V = 0 (noise);
// radiance cannot be negative, so it is clamped.
void resolve(const RenderSettings& s, bool fp64, std::size_t pixels, std::uint32_t batches,
             std::vector<Chunk>& chunks) {
  for (Chunk& c : chunks) {
    float* out = c.linear->as<float>();
    for (std::size_t i = 0; i < c.span.count * pixels * 4; ++i)
      out[i] = std::max(0.0f, fp64 ? float(c.accumulator->as<double>()[i] / batches)
                                   : c.accumulator->as<float>()[i] / float(batches));
    if (s.background.kind != api::Background::Kind::Transparent &&
        s.background.kind != api::Background::Kind::Color)
      for (std::size_t i = 0; i < c.span.count * pixels; ++i) out[i * 4 + 3] = 1.0f;
  }
}

}  // namespace

api::Status render_monte_carlo(Device& device, const RenderSettings& s, const BatchTables& t,
                               std::vector<Chunk>& chunks,
                               std::chrono::steady_clock::time_point deadline,
                               RenderResult& result) {
  const bool fp64 = s.quality.precision == api::Precision::Fp64;
  const std::size_t pixels = std::size_t(s.size) * s.size;
  const KernelSpec spec{kSwatchWorkgroup, sizeof(MonteCarloPush), lookup_table_sizes()};
  std::vector<const Kernel*> kernels;
  for (const Chunk& c : chunks) {
    Defines defines = kernel_defines(s.model, c.span);
    if (fp64) defines["PRECISION_FP64"] = "1";
    auto kernel = device.kernel("swatch_mc.comp", defines, spec);
    if (!kernel) return kernel.error();
    kernels.push_back(*kernel);
  }
  if (auto st = allocate_accumulators(device, pixels, fp64 ? 8 : 4, chunks); !st) return st;
  const int bounces = std::clamp(s.quality.bounces, 1, 256);
  const SampleSchedule schedule = plan_samples(s.quality.samples, bounces);
  std::uint64_t chunk_pixels = 0;
  for (const Chunk& c : chunks)
    chunk_pixels = std::max<std::uint64_t>(chunk_pixels, std::uint64_t(c.span.count) * pixels);
  std::uint32_t done = 0;
  std::chrono::steady_clock::duration slowest_round{0};
  while (done < schedule.total) {
    const auto round_start = std::chrono::steady_clock::now();
    if (deadline - round_start < slowest_round)
      return api::make_error(api::ErrorCode::DeadlineExceeded,
                             "the render would not finish before its deadline: stopped after " +
                                 std::to_string(done) + " of " + std::to_string(schedule.total) +
                                 " samples per pixel (timeout_ms, capped by --render-deadline-ms)");
    const std::uint32_t step = round_samples(schedule, done, chunk_pixels, kWorkPerDispatch);
    std::vector<Dispatch> round;
    for (std::size_t k = 0; k < chunks.size(); ++k) {
      const Chunk& c = chunks[k];
      std::vector<BufferBinding> buffers = table_bindings(t);
      buffers.push_back({Binding::EnvCdf, t.env.cdf.get()});
      buffers.push_back({Binding::Accumulator, c.accumulator.get()});
      buffers.push_back({Binding::Moments, c.moments.get()});
      buffers.push_back({Binding::BatchSum, c.batch_sum.get()});
      round.push_back({kernels[k], std::move(buffers),
                       push_bytes(MonteCarloPush{
                           s.size, int(c.span.first), background_code(s.background), s.quality.seed,
                           done, step, schedule.batch, bounces, environment_frame(s)}),
                       groups_for(s.size, kSwatchWorkgroup.x),
                       groups_for(s.size, kSwatchWorkgroup.y), std::uint32_t(c.span.count)});
    }
    if (auto st = device.run(round); !st) return st;
    slowest_round = std::max(slowest_round, std::chrono::steady_clock::now() - round_start);
    result.dispatches += int(round.size());
    done += step;
    const std::uint32_t batches = done / schedule.batch;
    if (s.quality.target_error > 0 && done % schedule.batch == 0 && batches >= 8) {
      std::tie(result.std_error_rms, result.std_error_max) =
          std_errors(fp64, chunks, pixels, batches);
      if (result.std_error_rms < s.quality.target_error) break;
    }
  }
  const std::uint32_t batches = done / schedule.batch;
  if (s.quality.target_error <= 0 && batches > 1)
    std::tie(result.std_error_rms, result.std_error_max) =
        std_errors(fp64, chunks, pixels, batches);
  result.samples = int(done);
  resolve(s, fp64, pixels, batches, chunks);
  return api::ok_status();
}

}  // namespace swatchd::compute
