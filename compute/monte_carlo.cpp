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
  std::int32_t slot_base;      // the first job's slot in its chunk's buffers
  std::int32_t light_samples;  // environment samples per path
  std::int32_t
      filtered;    // > 0: filtered importance sampling, lobe samples per ray; < 0: quadrature
  float lod_bias;  // filtered sampling: added to the pyramid level; quadrature: tolerance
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

// The buffers of one chunk's Monte Carlo dispatch: the tables, the CDF and its accumulators.
std::vector<BufferBinding> chunk_bindings(const BatchTables& t, const Chunk& c) {
  std::vector<BufferBinding> buffers = table_bindings(t);
  buffers.push_back({Binding::EnvCdf, t.env.cdf.get()});
  buffers.push_back({Binding::Accumulator, c.accumulator.get()});
  buffers.push_back({Binding::Moments, c.moments.get()});
  buffers.push_back({Binding::BatchSum, c.batch_sum.get()});
  return buffers;
}

// The standard error of each pixel mean (luminance, from the spread of its n batch means),
// relative to max(mean, 0.05), of slot `j` of chunk `c` with `n` batches: (sum of squares over
// its pixels, largest).
template <class Real>
std::pair<double, double> slot_errors(const Chunk& c, std::size_t j, std::size_t pixels,
                                      std::uint32_t n) {
  const Real* acc = c.accumulator->as<Real>();
  const Real* mom = c.moments->as<Real>();
  double sum_sq = 0, worst = 0;
  for (std::size_t i = j * pixels; i < (j + 1) * pixels; ++i) {
    const double sum = 0.2126 * double(acc[i * 4]) + 0.7152 * double(acc[i * 4 + 1]) +
                       0.0722 * double(acc[i * 4 + 2]);
    const double mean = sum / n;
    const double var = std::max(0.0, (double(mom[i]) - sum * mean) / (n - 1));
    const double e = std::sqrt(var / n) / std::max(mean, 0.05);
    sum_sq += e * e;
    worst = std::max(worst, e);
  }
  return {sum_sq, worst};
}

std::pair<double, double> slot_errors(bool fp64, const Chunk& c, std::size_t j, std::size_t pixels,
                                      std::uint32_t batches) {
  return fp64 ? slot_errors<double>(c, j, pixels, batches)
              : slot_errors<float>(c, j, pixels, batches);
}

// Filtered importance sampling reads each lobe sample at the pyramid level whose texels span the
// sample's solid angle, plus this. Krivanek & Colbert add 1; here 0 measured better (studio,
// physical, 64 x 64, 16 samples x 2 rays: gold r0.05 / r0.3 at 4.75 / 4.26 against 8.73 / 9.15
// per 255 with +1; docs/quality.md).
constexpr float kFilteredLodBias = 0.0f;

// The variants filtered importance sampling covers (shade_fis): no transmission (the refraction
// chain), no clear coat and no anisotropy. The others keep Monte Carlo.
bool filtered_variant(const Defines& d) {
  return !d.count("FEATURE_TRANSMISSION") && !d.count("FEATURE_CLEARCOAT") &&
         !d.count("FEATURE_ANISOTROPY");
}

// Camera rays per pixel of the deterministic pass: the quadrature's most (toward the silhouette),
// or filtered sampling's.
std::uint32_t deterministic_rays(const api::Quality& q) {
  return std::uint32_t(q.quadrature_tolerance > 0 ? std::clamp(q.quadrature_rays, 1, 256)
                                                  : std::clamp(q.filtered_rays, 1, 256));
}

// Per job of a chunk: the samples taken so far, and whether it still takes more.
struct SlotState {
  std::uint32_t done = 0;
  bool active = true;
  bool filtered = false;         // resolved by filtered importance sampling (one pass, no batches)
  double sum_sq = 0, worst = 0;  // of its last error estimate
};

// The mean of the batch means is the linear image (premultiplied by coverage). A pixel can come
// out a hair below 0 only through the gltf model's negative residual near N.V = 0 (noise);
// radiance cannot be negative, so it is clamped.
void resolve(const RenderSettings& s, bool fp64, std::size_t pixels, std::uint32_t batch,
             const std::vector<std::vector<SlotState>>& slots, std::vector<Chunk>& chunks) {
  for (std::size_t k = 0; k < chunks.size(); ++k) {
    Chunk& c = chunks[k];
    float* out = c.linear->as<float>();
    for (std::size_t j = 0; j < c.span.count; ++j) {
      const std::uint32_t batches =
          slots[k][j].filtered ? 1 : std::max<std::uint32_t>(slots[k][j].done / batch, 1);
      for (std::size_t i = j * pixels * 4; i < (j + 1) * pixels * 4; ++i)
        out[i] = std::max(0.0f, fp64 ? float(c.accumulator->as<double>()[i] / batches)
                                     : c.accumulator->as<float>()[i] / float(batches));
    }
    if (s.background.kind != api::Background::Kind::Transparent &&
        s.background.kind != api::Background::Kind::Color)
      for (std::size_t i = 0; i < c.span.count * pixels; ++i) out[i * 4 + 3] = 1.0f;
  }
}

// The deterministic pass: every camera ray of the jobs filtered importance sampling or the
// quadrature covers (`covered[k][j]`, job j of chunk k), in rounds of bounded dispatches (a few
// rays each) over runs of consecutive covered jobs; the last ray of a pixel resolves it into
// the accumulator (swatch_mc.comp, filtered_main).
api::Status render_filtered(Device& device, const RenderSettings& s, const BatchTables& t,
                            std::vector<Chunk>& chunks, const std::vector<const Kernel*>& kernels,
                            const std::vector<std::vector<bool>>& covered,
                            std::chrono::steady_clock::time_point deadline, RenderResult& result,
                            std::chrono::steady_clock::duration& slowest_round) {
  const bool quadrature = s.quality.quadrature_tolerance > 0;
  const int filtered = quadrature ? -1 : std::clamp(s.quality.filtered_samples, 0, 1024);
  // The tolerance's floor keeps a ray's loop nest (the texels it refines) far below llvmpipe's
  // 65,535 iterations (docs/rendering.md): about 3,000 for gold r0.3 at 0.003.
  const float lod_bias =
      quadrature ? float(std::clamp(s.quality.quadrature_tolerance, 0.003, 1.0)) : kFilteredLodBias;
  const std::uint32_t rays = deterministic_rays(s.quality);
  const std::uint64_t pixels = std::uint64_t(s.size) * s.size;
  std::uint64_t work = 0;  // lobe samples per ray over the covered chunks, in Monte Carlo samples
  for (std::size_t k = 0; k < chunks.size(); ++k)
    work = std::max<std::uint64_t>(
        work, std::uint64_t(std::count(covered[k].begin(), covered[k].end(), true)) * pixels);
  if (work == 0) return api::ok_status();
  // A lobe sample costs about a fifth of a Monte Carlo sample (one BSDF and four environment
  // samples with their CDF searches).
  // A quadrature ray costs about what 300 lobe samples do (docs/quality.md).
  const std::uint64_t per_ray = quadrature ? 300 : filtered + std::max(filtered / 4, 4);
  work = std::max<std::uint64_t>(1, work * per_ray / 5);
  const std::uint32_t per_round =
      std::uint32_t(std::clamp<std::uint64_t>(kWorkPerDispatch / work, 1, rays));
  for (std::uint32_t first = 0; first < rays; first += per_round) {
    const auto round_start = std::chrono::steady_clock::now();
    if (deadline - round_start < slowest_round)
      return api::make_error(api::ErrorCode::DeadlineExceeded,
                             "the render would not finish before its deadline: stopped after " +
                                 std::to_string(first) + " of " + std::to_string(rays) +
                                 " camera rays per pixel (timeout_ms, capped by "
                                 "--render-deadline-ms)");
    std::vector<Dispatch> round;
    for (std::size_t k = 0; k < chunks.size(); ++k) {
      const Chunk& c = chunks[k];
      for (std::size_t j = 0; j < c.span.count;) {
        if (!covered[k][j]) {
          ++j;
          continue;
        }
        std::size_t end = j;
        while (end < c.span.count && covered[k][end]) ++end;
        round.push_back({kernels[k], chunk_bindings(t, c),
                         push_bytes(MonteCarloPush{
                             s.size, int(c.span.first + j), background_code(s.background),
                             s.quality.seed, first, std::min(per_round, rays - first), rays, 1,
                             int(j), 1, filtered, lod_bias, environment_frame(s)}),
                         groups_for(s.size, kSwatchWorkgroup.x),
                         groups_for(s.size, kSwatchWorkgroup.y), std::uint32_t(end - j)});
        j = end;
      }
    }
    if (auto st = device.run(round); !st) return st;
    slowest_round = std::max(slowest_round, std::chrono::steady_clock::now() - round_start);
    result.dispatches += int(round.size());
  }
  return api::ok_status();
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
  std::vector<std::vector<bool>> covered;  // per chunk and job: resolved by the deterministic pass
  const bool quadrature = s.quality.quadrature_tolerance > 0;
  const bool deterministic = !fp64 && (quadrature || s.quality.filtered_samples > 0);
  for (const Chunk& c : chunks) {
    Defines defines = kernel_defines(s.model, c.span);
    // The quadrature's core is Schlick's A and B from the table: a film's Fresnel is not. It
    // takes the jobs at least quadrature_min_roughness rough (by the factor: GpuMaterial's
    // params.y, in the jobs' sorted order).
    const bool variant = deterministic && filtered_variant(defines) &&
                         !(quadrature && defines.count("FEATURE_IRIDESCENCE"));
    std::vector<bool>& jobs = covered.emplace_back(c.span.count, variant);
    const GpuMaterial* materials = t.materials.as<GpuMaterial>();
    if (quadrature)
      for (std::size_t j = 0; j < c.span.count; ++j)
        jobs[j] = variant && materials[c.span.first + j].params[1] >=
                                 float(s.quality.quadrature_min_roughness);
    if (fp64) defines["PRECISION_FP64"] = "1";
    auto kernel = device.kernel("swatch_mc.comp", defines, spec);
    if (!kernel) return kernel.error();
    kernels.push_back(*kernel);
  }
  if (auto st = allocate_accumulators(device, pixels, fp64 ? 8 : 4, chunks); !st) return st;
  const int bounces = std::clamp(s.quality.bounces, 1, 256);
  const int light_samples = std::clamp(s.quality.light_samples, 1, 16);
  // Each sample's loops: its interior chords and its environment samples (both nest in the
  // sample loop; see plan_samples).
  SampleSchedule schedule = plan_samples(s.quality.samples, bounces + light_samples - 1);
  // Stopping on a target needs a spread of batch means: at least 8 batches within the cap.
  const bool adaptive = s.quality.target_error > 0;
  if (adaptive)
    while (schedule.batch > 1 && schedule.total / schedule.batch < 8) schedule.batch /= 2;
  std::uint64_t chunk_pixels = 0;
  std::vector<std::vector<SlotState>> slots;
  for (const Chunk& c : chunks) {
    chunk_pixels = std::max<std::uint64_t>(chunk_pixels, std::uint64_t(c.span.count) * pixels);
    slots.emplace_back(c.span.count);
  }
  std::chrono::steady_clock::duration slowest_round{0};
  bool any_active = true;
  if (auto st =
          render_filtered(device, s, t, chunks, kernels, covered, deadline, result, slowest_round);
      !st)
    return st;
  for (std::size_t k = 0; k < chunks.size(); ++k)
    for (std::size_t j = 0; j < chunks[k].span.count; ++j)
      if (covered[k][j]) {
        SlotState& slot = slots[k][j];
        slot.filtered = true;
        slot.active = false;
        slot.done = deterministic_rays(s.quality) *
                    std::uint32_t(quadrature ? 1 : std::clamp(s.quality.filtered_samples, 1, 1024));
      }
  // Each job stops on its own target: the jobs still taking samples are dispatched in runs of
  // consecutive slots (the samples of a job do not depend on which others run beside it).
  std::uint32_t done = 0;
  any_active = false;
  for (const auto& chunk_slots : slots)
    for (const SlotState& slot : chunk_slots) any_active = any_active || slot.active;
  while (done < schedule.total && any_active) {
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
      for (std::size_t j = 0; j < c.span.count;) {
        if (!slots[k][j].active) {
          ++j;
          continue;
        }
        std::size_t end = j;
        while (end < c.span.count && slots[k][end].active) ++end;
        std::vector<BufferBinding> buffers = chunk_bindings(t, c);
        round.push_back(
            {kernels[k], std::move(buffers),
             push_bytes(MonteCarloPush{s.size, int(c.span.first + j), background_code(s.background),
                                       s.quality.seed, done, step, schedule.batch, bounces, int(j),
                                       light_samples, 0, 0.0f, environment_frame(s)}),
             groups_for(s.size, kSwatchWorkgroup.x), groups_for(s.size, kSwatchWorkgroup.y),
             std::uint32_t(end - j)});
        j = end;
      }
    }
    if (auto st = device.run(round); !st) return st;
    slowest_round = std::max(slowest_round, std::chrono::steady_clock::now() - round_start);
    result.dispatches += int(round.size());
    done += step;
    any_active = false;
    const std::uint32_t batches = done / schedule.batch;
    const bool closed = done % schedule.batch == 0;
    for (std::size_t k = 0; k < chunks.size(); ++k)
      for (std::size_t j = 0; j < chunks[k].span.count; ++j) {
        SlotState& slot = slots[k][j];
        if (!slot.active) continue;
        slot.done = done;
        if (closed && batches >= 2 && (batches >= 8 || done >= schedule.total))
          std::tie(slot.sum_sq, slot.worst) = slot_errors(fp64, chunks[k], j, pixels, batches);
        if (adaptive && closed && batches >= 8 &&
            std::sqrt(slot.sum_sq / double(pixels)) < s.quality.target_error)
          slot.active = false;
        any_active = any_active || slot.active;
      }
  }
  double sum_sq = 0, worst = 0;
  std::uint32_t most = 0;
  for (std::size_t k = 0; k < chunks.size(); ++k)
    for (std::size_t j = 0; j < chunks[k].span.count; ++j) {
      const SlotState& slot = slots[k][j];
      sum_sq += slot.sum_sq;
      worst = std::max(worst, slot.worst);
      most = std::max(most, slot.done);
    }
  std::size_t jobs = 0;
  for (const Chunk& c : chunks) jobs += c.span.count;
  result.job_samples.assign(jobs, 0);
  result.job_std_error.assign(jobs, 0);
  for (std::size_t k = 0; k < chunks.size(); ++k)
    for (std::size_t j = 0; j < chunks[k].span.count; ++j) {
      const std::size_t job = chunks[k].span.first + j;  // sorted position (the caller reorders)
      if (job >= jobs) continue;
      result.job_samples[job] = int(slots[k][j].done);
      result.job_std_error[job] = std::sqrt(slots[k][j].sum_sq / double(pixels));
    }
  result.std_error_rms = std::sqrt(sum_sq / double(std::max<std::size_t>(jobs * pixels, 1)));
  result.std_error_max = worst;
  result.samples = int(most);
  resolve(s, fp64, pixels, schedule.batch, slots, chunks);
  return api::ok_status();
}

}  // namespace swatchd::compute
