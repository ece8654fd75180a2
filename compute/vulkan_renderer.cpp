// The Vulkan implementation of compute::Renderer: it checks the batch, plans its chunks
// (batch_plan), uploads what every dispatch reads, runs an integrator (split_sum or
// monte_carlo) and the display pass (tonemap_pass), and reads the images back in job order.
#include <algorithm>
#include <chrono>
#include <cstring>

#include "compute/batch_buffers.hpp"
#include "compute/batch_plan.hpp"
#include "compute/environment_cache.hpp"
#include "compute/environment_table.hpp"
#include "compute/features.hpp"
#include "compute/gpu_encoding.hpp"
#include "compute/lookup_tables.hpp"
#include "compute/monte_carlo.hpp"
#include "compute/renderer.hpp"
#include "compute/split_sum.hpp"
#include "compute/textures.hpp"
#include "compute/tonemap_pass.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

class VulkanRenderer final : public Renderer {
 public:
  static api::Expected<std::unique_ptr<Renderer>> create(const RendererConfig& config) {
    auto device = Device::create(config.device_substring, config.cache_dir, config.seed_dir);
    if (!device) return device.error();
    (*device)->set_max_idle_buffer_bytes(config.max_idle_buffer_bytes);
    std::unique_ptr<VulkanRenderer> r(
        new VulkanRenderer(std::move(*device), config.load_environment_file));
    auto tables = LookupTables::create(*r->device_);
    if (!tables) return tables.error();
    r->tables_ = std::move(*tables);
    // Prefilter the default environment before the renderer counts as created: a worker says
    // Hello (and the server turns ready) only once a default request would render at once.
    // Done in the background before, /readyz said ready seconds before the first request could
    // start: every request that came in the meantime waited, and a load test's first requests
    // (wrk) all sat in the queue. An error here is the first request's error, as before.
    const RenderSettings defaults;
    (void)r->environments_.get(defaults, prefilter_settings(defaults.quality));
    return std::unique_ptr<Renderer>(std::move(r));
  }

  DeviceInfo device_info() const override { return device_->info(); }
  std::vector<std::string> builtin_environments() const override {
    return builtin_environment_names();
  }

  api::Expected<RenderResult> render(const RenderBatch& batch) override {
    const auto t_prepare = std::chrono::steady_clock::now();
    const RenderSettings& s = batch.settings;
    if (auto st = check(batch); !st) return st.error();
    bool environment_hit = false;
    auto env = environments_.get(s, prefilter_settings(s.quality), &environment_hit);
    if (!env) return env.error();

    const std::size_t n = batch.jobs.size();
    const std::size_t pixels = std::size_t(s.size) * s.size;
    const bool monte_carlo = s.quality.integrator == api::Integrator::MonteCarlo;
    std::vector<Defines> features(n);
    for (std::size_t i = 0; i < n; ++i)
      features[i] = s.all_features ? all_feature_defines() : feature_defines(batch.jobs[i]);
    const std::size_t bytes_per_pixel = monte_carlo ? 40 : 16;  // fp64 accumulator + moments
    const BatchPlan plan = plan_batch(
        features, jobs_per_chunk(pixels, bytes_per_pixel,
                                 std::min<std::size_t>(kMaxDispatchBytes,
                                                       device_->info().max_storage_buffer_range),
                                 device_->info().max_workgroup_count_z));

    auto materials = device_->create_buffer(n * sizeof(GpuMaterial));
    if (!materials) return materials.error();
    for (std::size_t i = 0; i < n; ++i)
      (*materials)->as<GpuMaterial>()[i] = to_gpu(batch.jobs[plan.order[i]]);
    TextureBuffers textures;  // slots in the kernels' (sorted) job order
    if (auto st = upload_textures(build_texture_tables(batch, plan.order), textures); !st)
      return st.error();
    // Split sum writes display pixels itself when the linear ones are not wanted.
    const bool fused_display = s.want_display && !s.want_linear && !monte_carlo;
    auto chunks = allocate_chunks(plan, pixels, !fused_display, s.want_display);
    if (!chunks) return chunks.error();

    // The environment per pixel, shared by every plain swatch of this size (and kept for the
    // next request), when a chunk can read it: part of the environment lookup, so its one
    // kernel is not counted among the batch's variants.
    std::shared_ptr<const Buffer> env_table;
    if (!monte_carlo && s.environment_table &&
        std::any_of(plan.chunks.begin(), plan.chunks.end(),
                    [&](const ChunkSpan& c) { return reads_environment_table(s, c); })) {
      auto got = env_tables_.get(*env, s.size, environment_frame(s));
      if (!got) return got.error();
      env_table = std::move(*got);
    }
    RenderResult result;
    for (std::size_t i = 0; i < n; ++i) result.job_variants.push_back(feature_key(features[i]));
    result.variants = distinct_sorted(result.job_variants);
    (environment_hit ? result.environment_hits : result.environment_misses) = 1;
    const Device::Compiles compiles_before = device_->compiles();
    result.prepare_ms = ms_since(t_prepare);

    const auto t_render = std::chrono::steady_clock::now();
    const BatchTables tables{**materials,      **env,          textures, tables_->ggx(),
                             tables_->sheen(), env_table.get()};
    auto status = monte_carlo
                      ? render_monte_carlo(*device_, s, tables, *chunks, batch.deadline, result)
                      : render_split_sum(*device_, s, tables, *chunks, result);
    if (!status) return status.error();
    result.render_ms = ms_since(t_render);
    const Device::Compiles compiles = device_->compiles();
    result.variants_compiled = int(compiles.kernels - compiles_before.kernels);
    result.compile_ms = compiles.ms - compiles_before.ms;
    if (s.want_display && !fused_display)
      if (auto st = run_tonemap(*device_, s, *chunks, result); !st) return st.error();
    read_back(s, plan.order, *chunks, result);
    recycle(std::move(*materials), std::move(textures), std::move(*chunks));
    return result;
  }

 private:
  VulkanRenderer(std::unique_ptr<Device> device, EnvironmentFileLoader load_environment_file)
      : device_(std::move(device)),
        environments_(*device_, std::move(load_environment_file)),
        env_tables_(*device_) {}

  api::Status check(const RenderBatch& batch) const {
    const RenderSettings& s = batch.settings;
    if (batch.jobs.empty())
      return api::make_error(api::ErrorCode::Internal, "render: a batch needs at least one job");
    if (s.size < api::kSizeRange.min || s.size > api::kSizeRange.max)
      return api::make_error(api::ErrorCode::InvalidOption, "size: out of api::kSizeRange", "size");
    if (s.quality.integrator == api::Integrator::MonteCarlo &&
        s.quality.precision == api::Precision::Fp64 && !device_->info().shader_float64)
      return api::make_error(api::ErrorCode::InvalidOption,
                             "precision: fp64 needs a device with shaderFloat64; " +
                                 device_->info().device_name + " has none",
                             "precision");
    return api::ok_status();
  }

  template <class T>
  api::Status upload(const std::vector<T>& data, std::unique_ptr<Buffer>& out) {
    auto b = device_->create_buffer(std::max<std::size_t>(1, data.size()) * sizeof(T));
    if (!b) return b.error();
    std::memcpy((*b)->data(), data.data(), data.size() * sizeof(T));
    out = std::move(*b);
    return api::ok_status();
  }
  api::Status upload_textures(const TextureTables& t, TextureBuffers& out) {
    if (auto st = upload(t.textures, out.textures); !st) return st;
    if (auto st = upload(t.texels, out.texels); !st) return st;
    return upload(t.slots, out.slots);
  }

  // Each chunk's linear and display buffers, as wanted; the integrators add their own.
  api::Expected<std::vector<Chunk>> allocate_chunks(const BatchPlan& plan, std::size_t pixels,
                                                    bool want_linear, bool want_display) {
    std::vector<Chunk> chunks;
    for (const ChunkSpan& span : plan.chunks) {
      Chunk c;
      c.span = span;
      if (want_linear) {
        auto linear = device_->create_buffer(span.count * pixels * 16);
        if (!linear) return linear.error();
        c.linear = std::move(*linear);
      }
      if (want_display) {
        auto display = device_->create_buffer(span.count * pixels * 4);
        if (!display) return display.error();
        c.display = std::move(*display);
      }
      chunks.push_back(std::move(c));
    }
    return chunks;
  }

  // The batch's buffers back to the device's pool, for the next request.
  void recycle(std::unique_ptr<Buffer> materials, TextureBuffers textures,
               std::vector<Chunk> chunks) {
    device_->recycle(std::move(materials));
    device_->recycle(std::move(textures.textures));
    device_->recycle(std::move(textures.texels));
    device_->recycle(std::move(textures.slots));
    for (Chunk& c : chunks)
      for (auto* b :
           {&c.linear, &c.display, &c.truncation, &c.accumulator, &c.moments, &c.batch_sum})
        device_->recycle(std::move(*b));
  }

  // The chunks' images and truncation estimates, back in job order.
  static void read_back(const RenderSettings& s, const std::vector<std::size_t>& order,
                        const std::vector<Chunk>& chunks, RenderResult& result) {
    const std::size_t n = order.size();
    const std::size_t pixels = std::size_t(s.size) * s.size;
    if (s.want_linear) result.linear.resize(n);
    if (s.want_display) result.display.resize(n);
    result.truncation_max.assign(n, 0.0f);
    if (s.want_truncation && s.quality.integrator != api::Integrator::MonteCarlo)
      result.truncation.resize(n);
    // Monte Carlo's per-job figures come in sorted positions.
    if (result.job_samples.size() == n) {
      const auto samples = result.job_samples;
      const auto errors = result.job_std_error;
      for (std::size_t i = 0; i < n; ++i) {
        result.job_samples[order[i]] = samples[i];
        result.job_std_error[order[i]] = errors[i];
      }
    }
    for (const Chunk& c : chunks) {
      for (std::size_t j = 0; j < c.span.count; ++j) {
        const std::size_t job = order[c.span.first + j];
        if (c.truncation) {
          const float* t = c.truncation->as<float>() + j * pixels;
          result.truncation_max[job] = *std::max_element(t, t + pixels);
          if (s.want_truncation) result.truncation[job].assign(t, t + pixels);
        }
        if (s.want_linear) {
          const float* src = c.linear->as<float>() + j * pixels * 4;
          result.linear[job] = {s.size, s.size, std::vector<float>(src, src + pixels * 4)};
        }
        if (s.want_display) {
          const std::uint8_t* d = c.display->as<std::uint8_t>() + j * pixels * 4;
          result.display[job] = {s.size, s.size, std::vector<std::uint8_t>(d, d + pixels * 4)};
        }
      }
    }
  }

  std::unique_ptr<Device> device_;
  std::unique_ptr<LookupTables> tables_;
  EnvironmentCache environments_;
  EnvironmentTables env_tables_;
};

}  // namespace

api::Expected<std::unique_ptr<Renderer>> create_vulkan_renderer(const RendererConfig& config) {
  return VulkanRenderer::create(config);
}

}  // namespace swatchd::compute
