// The Vulkan implementation of compute::Renderer.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <list>
#include <map>
#include <mutex>
#include <tuple>

#include "api/srgb.hpp"
#include "compute/environment.hpp"
#include "compute/features.hpp"
#include "compute/gpu_types.hpp"
#include "compute/renderer.hpp"
#include "compute/textures.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {
namespace {

constexpr int kLutSize = 65;       // grid points per axis: roughness 0.25, 0.5 ... fall on it
constexpr int kSheenLutSize = 32;  // sheen albedo: N.V x sheen roughness in [0.07, 1]
// llvmpipe ends a loop nest after 65,535 iterations of its inner loops in all (README): the
// sample, anti-aliasing and interior-bounce loops together stay below this.
constexpr std::uint64_t kLoopNestBudget = 60000;
constexpr int kLutSamples = 2048;
constexpr std::size_t kMaxDispatchBytes = 64u << 20;  // per output buffer (lavapipe: 128 MiB range)
constexpr std::size_t kEnvironmentCacheSize = 8;
// Monte Carlo: pixel-samples per dispatch, so that no dispatch runs long (lavapipe cannot
// cancel one, reliability.md T13), and samples per pixel per dispatch (a shader loop bound).
constexpr std::uint64_t kMonteCarloWorkPerDispatch = 8u << 20;
constexpr std::uint32_t kMonteCarloMaxPerDispatch = 1024;

struct SwatchPush {
  std::int32_t size, job_base, background, aa_grid;
  std::int32_t transmission_samples, bounces, pad0, pad1;
};
struct MonteCarloPush {
  std::int32_t size, job_base, background;
  std::uint32_t seed, first_sample, sample_count, batch;
  std::int32_t bounces;
};
constexpr std::uint32_t kBatch = 64;  // samples per randomised-QMC batch (a power of two)
struct TonemapPush {
  std::array<float, 4> matte_color;
  std::uint32_t count, row_pitch;
  std::int32_t tonemap, matte;
};
struct LutPush {
  std::int32_t n;
  std::uint32_t samples;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

float finite_or(float v, float fallback, float hi) {
  return std::isfinite(v) ? std::clamp(v, 0.0f, hi) : fallback;
}

GpuMaterial to_gpu(const SwatchJob& job) {
  const api::Material& m = job.material;
  GpuMaterial g{};
  for (int i = 0; i < 4; ++i) g.base_color[i] = finite_or(m.base_color[i], 0, 1);
  const float strength = finite_or(m.emissive_strength, 0, 1e30f);
  for (int i = 0; i < 3; ++i)
    g.emissive[i] = std::min(finite_or(m.emissive[i], 0, 1) * strength, 1e30f);
  for (int i = 0; i < 3; ++i) g.specular[i] = finite_or(m.specular_color[i], 0, 1e30f);
  g.specular[3] = finite_or(m.specular, 0, 1);
  g.params[0] = finite_or(m.metallic, 0, 1);
  g.params[1] = finite_or(m.roughness, 0, 1);
  // f0 and 1/ior are computed in double from the exact IOR: see api::dielectric_f0.
  g.params[2] = float(api::dielectric_f0(job.ior));
  g.params[3] = job.ior == api::kInfiniteIorMode ? 0.0f : float(1.0 / job.ior);
  g.flags[0] = (job.ior == api::kInfiniteIorMode ? kMaterialIorInfinite : 0u) |
               (m.unlit ? kMaterialUnlit : 0u);
  g.transmission = {finite_or(m.transmission, 0, 1), finite_or(m.thickness, 0, 1e30f),
                    finite_or(m.dispersion, 0, 1e30f),
                    job.ior == api::kInfiniteIorMode ? 0.0f : float(std::min(job.ior, 1e30))};
  // Beer-Lambert: sigma = -ln(c) / d, in double, finite (c = 0 absorbs everything: 1e30 per
  // unit length; d = +inf absorbs nothing), so sigma * chord is never inf * 0.
  for (int i = 0; i < 3; ++i) {
    const double c = std::clamp(double(m.attenuation_color[i]), 0.0, 1.0);
    const double d = m.attenuation_distance;
    double sigma = 0;
    if (!(d > 0))
      sigma = 0;
    else if (c <= 0)
      sigma = 1e30;
    else if (std::isfinite(d))
      sigma = -std::log(c) / d;
    g.attenuation[i] = float(std::min(sigma, 1e30));
  }
  g.clearcoat = {finite_or(m.clearcoat, 0, 1), finite_or(m.clearcoat_roughness, 0, 1), 0, 0};
  // iridescence.w is the film thickness the shader uses: the maximum, unless a thickness texture
  // mixes min..max per texel (the extension's rule).
  g.iridescence = {finite_or(m.iridescence, 0, 1), finite_or(m.iridescence_ior, 1, 1e30f),
                   finite_or(m.iridescence_thickness_min, 0, 1e30f),
                   finite_or(m.iridescence_thickness_max, 0, 1e30f)};
  g.sheen = {finite_or(m.sheen_color[0], 0, 1), finite_or(m.sheen_color[1], 0, 1),
             finite_or(m.sheen_color[2], 0, 1), finite_or(m.sheen_roughness, 0, 1)};
  return g;
}

PrefilterSettings prefilter_settings(const api::Quality& q) {
  PrefilterSettings p;
  p.max_base_width = q.env_width;
  p.samples = q.prefilter_samples;
  p.specular_levels = q.specular_levels;
  p.irradiance_width = q.irradiance_width;
  return p;
}

int background_code(const api::Background& b) {
  switch (b.kind) {
    case api::Background::Kind::Checker:
      return 0;
    case api::Background::Kind::Environment:
      return 1;
    case api::Background::Kind::Pattern:
      return 3;
    default:
      return 2;  // transparent or a colour: a matte composited after tone mapping
  }
}

// A contiguous run of jobs rendered by one dispatch, with its buffers.
struct Chunk {
  std::size_t first = 0, count = 0;  // positions in the variant-sorted job order
  Defines features;                  // the variant of every job in the chunk
  std::unique_ptr<Buffer> linear, display, accumulator, moments, batch_sum, truncation;
};

class VulkanRenderer final : public Renderer {
 public:
  static api::Expected<std::unique_ptr<Renderer>> create(const RendererConfig& config) {
    auto device = Device::create(config.device_substring);
    if (!device) return device.error();
    std::unique_ptr<VulkanRenderer> r(new VulkanRenderer(std::move(*device)));
    if (auto s = r->build_lut(); !s) return s.error();
    // Warm the default environment so the first request does not pay for its prefilter.
    if (auto e = r->environment("studio", nullptr, api::Quality{}); !e) return e.error();
    return std::unique_ptr<Renderer>(std::move(r));
  }

  DeviceInfo device_info() const override { return device_->info(); }
  std::vector<std::string> builtin_environments() const override {
    return builtin_environment_names();
  }

  api::Expected<RenderResult> render(const RenderBatch& batch) override {
    const auto t_prepare = std::chrono::steady_clock::now();
    const RenderSettings& s = batch.settings;
    if (batch.jobs.empty())
      return api::make_error(api::ErrorCode::Internal, "render: a batch needs at least one job");
    if (s.size < 16 || s.size > 2048)
      return api::make_error(api::ErrorCode::InvalidOption, "size: 16 to 2048 pixels", "size");
    const bool monte_carlo = s.quality.integrator == api::Integrator::MonteCarlo;
    if (monte_carlo && s.quality.precision == api::Precision::Fp64 &&
        !device_->info().shader_float64)
      return api::make_error(api::ErrorCode::InvalidOption,
                             "precision: fp64 needs a device with shaderFloat64; " +
                                 device_->info().device_name + " has none",
                             "precision");

    auto env_or = environment(s.environment, s.custom_environment, s.quality);
    if (!env_or) return env_or.error();
    const std::shared_ptr<PrefilteredEnvironment> env = *env_or;

    const std::size_t n = batch.jobs.size();
    const std::size_t pixels = std::size_t(s.size) * s.size;
    // Group the jobs by variant (stable: request order within a variant); order[i] is the job
    // at sorted position i.
    std::vector<Defines> features(n);
    for (std::size_t i = 0; i < n; ++i)
      features[i] = s.all_features ? all_feature_defines() : feature_defines(batch.jobs[i]);
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return features[a] < features[b]; });
    auto materials = device_->create_buffer(n * sizeof(GpuMaterial));
    if (!materials) return materials.error();
    for (std::size_t i = 0; i < n; ++i)
      (*materials)->as<GpuMaterial>()[i] = to_gpu(batch.jobs[order[i]]);
    // Textures, their slots in the kernels' (sorted) job order.
    TextureBuffers texture_buffers;
    if (auto st = upload_textures(build_texture_tables(batch, order), texture_buffers); !st)
      return st.error();

    // As few chunks as the buffer range and workgroup-count limits allow.
    const DeviceInfo& info = device_->info();
    const std::size_t bytes_per_pixel = monte_carlo ? 40 : 16;  // fp64 accumulator + moments
    const std::size_t range =
        std::min<std::size_t>(kMaxDispatchBytes, info.max_storage_buffer_range);
    const std::size_t per_chunk = std::max<std::size_t>(
        1,
        std::min<std::size_t>({range / (pixels * bytes_per_pixel), info.max_workgroup_count_z, n}));
    std::vector<Chunk> chunks;
    for (std::size_t first = 0; first < n;) {
      Chunk c;
      c.first = first;
      c.features = features[order[first]];
      c.count = 1;
      while (c.count < per_chunk && first + c.count < n &&
             features[order[first + c.count]] == c.features)
        ++c.count;
      first += c.count;
      auto linear = device_->create_buffer(c.count * pixels * 16);
      if (!linear) return linear.error();
      c.linear = std::move(*linear);
      if (!monte_carlo) {
        auto truncation = device_->create_buffer(c.count * pixels * sizeof(float));
        if (!truncation) return truncation.error();
        c.truncation = std::move(*truncation);
      }
      if (s.want_display) {
        auto display = device_->create_buffer(c.count * pixels * 4);
        if (!display) return display.error();
        c.display = std::move(*display);
      }
      chunks.push_back(std::move(c));
    }

    RenderResult result;
    for (std::size_t i = 0; i < n; ++i) result.job_variants.push_back(feature_key(features[i]));
    result.variants = result.job_variants;
    std::sort(result.variants.begin(), result.variants.end());
    result.variants.erase(std::unique(result.variants.begin(), result.variants.end()),
                          result.variants.end());
    const std::size_t kernels_before = device_->compiled_kernels();
    result.prepare_ms = ms_since(t_prepare);
    const auto t_render = std::chrono::steady_clock::now();
    auto sheen = sheen_binding(chunks);
    if (!sheen) return sheen.error();
    const Tables tables{**materials, *env, texture_buffers, **sheen};
    auto status = monte_carlo ? render_monte_carlo(s, tables, pixels, chunks, result)
                              : render_split_sum(s, tables, chunks, result);
    if (!status) return status.error();
    result.render_ms = ms_since(t_render);
    result.variants_compiled = int(device_->compiled_kernels() - kernels_before);

    if (s.want_display) {
      auto tonemap = device_->kernel("tonemap.comp", {}, 2, sizeof(TonemapPush));
      if (!tonemap) return tonemap.error();
      std::vector<Dispatch> pass;
      for (const Chunk& c : chunks) {
        const std::uint32_t count = std::uint32_t(c.count * pixels);
        const std::uint32_t pitch = 256u * 1024u;
        TonemapPush push{};
        if (s.background.kind == api::Background::Kind::Color)
          for (int i = 0; i < 3; ++i) push.matte_color[i] = api::srgb_decode(s.background.srgb[i]);
        push.count = count;
        push.row_pitch = pitch;
        push.tonemap = s.tonemap == api::Tonemap::PbrNeutral ? 0
                       : s.tonemap == api::Tonemap::Aces     ? 1
                                                             : 2;
        push.matte = s.background.kind == api::Background::Kind::Transparent ? 1
                     : s.background.kind == api::Background::Kind::Color     ? 2
                                                                             : 0;
        pass.push_back({*tonemap,
                        {c.linear.get(), c.display.get()},
                        push_bytes(push),
                        1024u,
                        (count + pitch - 1) / pitch,
                        1u});
      }
      const auto t_tonemap = std::chrono::steady_clock::now();
      if (auto st = device_->run(pass); !st) return st.error();
      result.tonemap_ms = ms_since(t_tonemap);
      result.dispatches += int(pass.size());
    }

    // Back to job order.
    if (s.want_linear) result.linear.resize(n);
    if (s.want_display) result.display.resize(n);
    result.truncation_max.assign(n, 0.0f);
    if (s.want_truncation && !monte_carlo) result.truncation.resize(n);
    for (const Chunk& c : chunks) {
      for (std::size_t j = 0; j < c.count; ++j) {
        const std::size_t job = order[c.first + j];
        if (c.truncation) {
          const float* t = c.truncation->as<float>() + j * pixels;
          result.truncation_max[job] = *std::max_element(t, t + pixels);
          if (s.want_truncation) result.truncation[job].assign(t, t + pixels);
        }
        if (s.want_linear) {
          LinearImage& li = result.linear[job];
          li = {s.size, s.size, {}};
          const float* src = c.linear->as<float>() + j * pixels * 4;
          li.rgba.assign(src, src + pixels * 4);
        }
        if (s.want_display) {
          DisplayImage& di = result.display[job];
          di = {s.size, s.size, {}};
          const std::uint8_t* d = c.display->as<std::uint8_t>() + j * pixels * 4;
          di.rgba.assign(d, d + pixels * 4);
        }
      }
    }
    return result;
  }

 private:
  explicit VulkanRenderer(std::unique_ptr<Device> device) : device_(std::move(device)) {}

  // The defines of one variant: the model, the table sizes, and the chunk's feature set.
  Defines variant_defines(const RenderSettings& s, const Chunk& c) const {
    Defines d = c.features;
    d[s.model == api::Model::Physical ? "MODEL_PHYSICAL" : "MODEL_GLTF"] = "1";
    d["LUT_SIZE"] = std::to_string(kLutSize);
    d["SHEEN_LUT_SIZE"] = std::to_string(kSheenLutSize);
    return d;
  }

  // The three texture buffers of textures.glsl.
  struct TextureBuffers {
    std::unique_ptr<Buffer> textures, texels, slots;
  };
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

  // What every dispatch of a batch reads, whichever chunk it renders.
  struct Tables {
    const Buffer& materials;
    const PrefilteredEnvironment& env;
    const TextureBuffers& textures;
    const Buffer& sheen;
  };

  api::Status render_split_sum(const RenderSettings& s, const Tables& t, std::vector<Chunk>& chunks,
                               RenderResult& result) {
    std::vector<Dispatch> pass;
    const std::uint32_t groups = std::uint32_t((s.size + 7) / 8);
    const int aa = std::clamp(s.quality.aa, 1, 8);
    const int bounces = std::clamp(s.quality.bounces, 1, 256);
    // Paths per rough transmissive point: a power of two <= 64, within the loop-nest budget.
    int paths = 1;
    while (paths < 64 && paths * 2 <= s.quality.transmission_samples &&
           std::uint64_t(paths) * 2 * aa * aa * bounces <= kLoopNestBudget)
      paths *= 2;
    for (const Chunk& c : chunks) {
      Defines defines = variant_defines(s, c);
      if (s.quality.lighting == api::Lighting::Draft) defines["LIGHTING_DRAFT"] = "1";
      auto kernel = device_->kernel("swatch.comp", defines, 10, sizeof(SwatchPush));
      if (!kernel) return kernel.error();
      pass.push_back({*kernel,
                      {&t.materials, c.linear.get(), t.env.texels.get(), t.env.layout.get(),
                       lut_.get(), &t.sheen, c.truncation.get(), t.textures.textures.get(),
                       t.textures.texels.get(), t.textures.slots.get()},
                      push_bytes(SwatchPush{s.size, int(c.first), background_code(s.background), aa,
                                            paths, bounces, 0, 0}),
                      groups,
                      groups,
                      std::uint32_t(c.count)});
    }
    result.dispatches += int(pass.size());
    return device_->run(pass);
  }

  // Progressive accumulation: rounds of bounded dispatches until the sample budget is spent or
  // (target_error > 0) every pixel's estimated standard error is below the target.
  api::Status render_monte_carlo(const RenderSettings& s, const Tables& t, std::size_t pixels,
                                 std::vector<Chunk>& chunks, RenderResult& result) {
    const bool fp64 = s.quality.precision == api::Precision::Fp64;
    std::vector<const Kernel*> kernels;
    for (const Chunk& c : chunks) {
      Defines defines = variant_defines(s, c);
      if (fp64) defines["PRECISION_FP64"] = "1";
      auto kernel = device_->kernel("swatch_mc.comp", defines, 12, sizeof(MonteCarloPush));
      if (!kernel) return kernel.error();
      kernels.push_back(*kernel);
    }
    const int bounces = std::clamp(s.quality.bounces, 1, 256);
    const std::uint32_t max_per_dispatch = std::uint32_t(
        std::min<std::uint64_t>(kMonteCarloMaxPerDispatch, kLoopNestBudget / bounces));
    const std::size_t real_bytes = fp64 ? 8 : 4;
    for (Chunk& c : chunks) {
      auto acc = device_->create_buffer(c.count * pixels * 4 * real_bytes);
      if (!acc) return acc.error();
      auto mom = device_->create_buffer(c.count * pixels * real_bytes);
      if (!mom) return mom.error();
      auto open = device_->create_buffer(c.count * pixels * 4 * real_bytes);
      if (!open) return open.error();
      c.accumulator = std::move(*acc);
      c.moments = std::move(*mom);
      c.batch_sum = std::move(*open);
      for (Buffer* b : {c.accumulator.get(), c.moments.get(), c.batch_sum.get()})
        std::memset(b->data(), 0, b->size());
    }
    // Samples come in batches; the total is a whole number of batches.
    const std::uint32_t requested = std::uint32_t(std::clamp(s.quality.samples, 1, 1 << 20));
    std::uint32_t batch = 1;
    while (batch < kBatch && batch * 2 <= requested) batch *= 2;
    const std::uint32_t total = (requested + batch - 1) / batch * batch;
    std::uint32_t done = 0;
    const std::uint32_t groups = std::uint32_t((s.size + 7) / 8);
    while (done < total) {
      std::vector<Dispatch> round;
      // The largest power-of-two step within the work bound; it divides the batch, or is a
      // whole number of batches, so batches close inside a dispatch.
      std::uint64_t work = 0;
      for (const Chunk& c : chunks)
        work = std::max<std::uint64_t>(work, std::uint64_t(c.count) * pixels);
      std::uint32_t step = 1;
      while (step * 2 <= max_per_dispatch &&
             std::uint64_t(step) * 2 * work <= kMonteCarloWorkPerDispatch &&
             step * 2 <= total - done)
        step *= 2;
      if (step > batch) step = step / batch * batch;
      for (std::size_t k = 0; k < chunks.size(); ++k) {
        const Chunk& c = chunks[k];
        round.push_back(
            {kernels[k],
             {&t.materials, c.accumulator.get(), c.moments.get(), t.env.texels.get(),
              t.env.layout.get(), lut_.get(), t.env.cdf.get(), c.batch_sum.get(), &t.sheen,
              t.textures.textures.get(), t.textures.texels.get(), t.textures.slots.get()},
             push_bytes(MonteCarloPush{s.size, int(c.first), background_code(s.background),
                                       s.quality.seed, done, step, batch, bounces}),
             groups,
             groups,
             std::uint32_t(c.count)});
      }
      if (auto st = device_->run(round); !st) return st;
      result.dispatches += int(round.size());
      done += step;
      const std::uint32_t batches = done / batch;
      if (s.quality.target_error > 0 && done % batch == 0 && batches >= 8) {
        std::tie(result.std_error_rms, result.std_error_max) =
            fp64 ? std_errors<double>(chunks, pixels, batches)
                 : std_errors<float>(chunks, pixels, batches);
        if (result.std_error_rms < s.quality.target_error) break;
      }
    }
    const std::uint32_t batches = done / batch;
    if (s.quality.target_error <= 0 && batches > 1)
      std::tie(result.std_error_rms, result.std_error_max) =
          fp64 ? std_errors<double>(chunks, pixels, batches)
               : std_errors<float>(chunks, pixels, batches);
    result.samples = int(done);
    // Resolve: the mean of the batch means is the linear image (premultiplied by coverage).
    // A pixel can come out a hair below 0 only through the gltf model's negative residual near
    // N.V = 0 (noise); radiance cannot be negative, so it is clamped.
    for (Chunk& c : chunks) {
      float* out = c.linear->as<float>();
      for (std::size_t i = 0; i < c.count * pixels * 4; ++i)
        out[i] = std::max(0.0f, fp64 ? float(c.accumulator->as<double>()[i] / batches)
                                     : c.accumulator->as<float>()[i] / float(batches));
      if (s.background.kind != api::Background::Kind::Transparent &&
          s.background.kind != api::Background::Kind::Color)
        for (std::size_t i = 0; i < c.count * pixels; ++i) out[i * 4 + 3] = 1.0f;
    }
    return api::ok_status();
  }

  // The standard error of each pixel mean (luminance, from the spread of its n batch means),
  // relative to max(mean, 0.05): returns (root mean square over pixels, largest).
  template <class Real>
  static std::pair<double, double> std_errors(const std::vector<Chunk>& chunks, std::size_t pixels,
                                              std::uint32_t n) {
    double sum_sq = 0, worst = 0;
    std::size_t count = 0;
    for (const Chunk& c : chunks) {
      const Real* acc = c.accumulator->as<Real>();
      const Real* mom = c.moments->as<Real>();
      for (std::size_t i = 0; i < c.count * pixels; ++i) {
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

  api::Status build_lut() {
    auto kernel = device_->kernel("brdf_lut.comp", {}, 1, sizeof(LutPush));
    if (!kernel) return kernel.error();
    auto lut = device_->create_buffer(std::size_t(kLutSize) * kLutSize * 16);
    if (!lut) return lut.error();
    lut_ = std::move(*lut);
    const std::uint32_t groups = (kLutSize + 7) / 8;
    if (auto st = device_->run({{*kernel,
                                 {lut_.get()},
                                 push_bytes(LutPush{kLutSize, kLutSamples}),
                                 groups,
                                 groups,
                                 1}});
        !st)
      return st;
    // Channel w: E_avg(roughness) = 2 Int_0^1 E(mu) mu dmu, E = A + B (trapezoid over the row),
    // the cosine-weighted average albedo that the Kulla-Conty lobe needs.
    float* t = lut_->as<float>();
    for (int j = 0; j < kLutSize; ++j) {
      double e_avg = 0;
      for (int i = 0; i + 1 < kLutSize; ++i) {
        const double m0 = double(i) / (kLutSize - 1), m1 = double(i + 1) / (kLutSize - 1);
        const float* a = &t[(j * kLutSize + i) * 4];
        const float* b = &t[(j * kLutSize + i + 1) * 4];
        e_avg += 0.5 * ((a[0] + a[1]) * m0 + (b[0] + b[1]) * m1) * (m1 - m0);
      }
      for (int i = 0; i < kLutSize; ++i)
        t[(j * kLutSize + i) * 4 + 3] = float(std::min(2 * e_avg, 1.0));
    }
    return api::ok_status();
  }

  // The buffer a kernel's sheen-table binding gets: the sheen table, built on the first batch
  // that has a FEATURE_SHEEN variant (about 0.5 s of CPU that no other material should pay at
  // start-up), or, for variants that never read it, any buffer (the GGX table).
  api::Expected<const Buffer*> sheen_binding(const std::vector<Chunk>& chunks) {
    const bool needed = std::any_of(chunks.begin(), chunks.end(), [](const Chunk& c) {
      return c.features.count("FEATURE_SHEEN") > 0;
    });
    if (!needed) return lut_.get();
    std::lock_guard<std::mutex> lock(sheen_mutex_);
    if (!sheen_lut_)
      if (auto st = build_sheen_lut(); !st) return st.error();
    return sheen_lut_.get();
  }

  // Directional albedo of the sheen lobe (Charlie D, Ashikhmin V, no Fresnel), on the CPU:
  // E(mu, r) = Int f(v, l) (n.l) dl by a midpoint rule over (cos theta_l, phi), 128 x 64 cells
  // (the lobe is smooth for r >= 0.07, layers.glsl's floor). r spans [0.07, 1].
  api::Status build_sheen_lut() {
    auto lut = device_->create_buffer(std::size_t(kSheenLutSize) * kSheenLutSize * sizeof(float));
    if (!lut) return lut.error();
    float* out = (*lut)->as<float>();
    constexpr int kTheta = 128, kPhi = 64;
    for (int j = 0; j < kSheenLutSize; ++j) {
      const double r = 0.07 + 0.93 * j / (kSheenLutSize - 1);
      const double inv_alpha = 1.0 / (r * r);
      for (int i = 0; i < kSheenLutSize; ++i) {
        const double mu_v = std::max(double(i) / (kSheenLutSize - 1), 1e-4);
        const double vx = std::sqrt(1 - mu_v * mu_v), vz = mu_v;
        double e = 0;
        for (int a = 0; a < kTheta; ++a) {
          const double mu_l = (a + 0.5) / kTheta;
          const double sl = std::sqrt(1 - mu_l * mu_l);
          for (int b = 0; b < kPhi; ++b) {
            const double phi = 2 * M_PI * (b + 0.5) / kPhi;
            double hx = vx + sl * std::cos(phi), hy = sl * std::sin(phi), hz = vz + mu_l;
            const double len = std::sqrt(hx * hx + hy * hy + hz * hz);
            const double nh = hz / len;
            const double d = (2 + inv_alpha) *
                             std::pow(std::max(1 - nh * nh, 0.0), 0.5 * inv_alpha) / (2 * M_PI);
            const double v = 1 / (4 * (mu_l + mu_v - mu_l * mu_v));
            e += d * v * mu_l;  // dl = d(mu_l) d(phi)
          }
        }
        out[j * kSheenLutSize + i] = float(e * (1.0 / kTheta) * (2 * M_PI / kPhi));
      }
    }
    sheen_lut_ = std::move(*lut);
    return api::ok_status();
  }

  // The prefiltered environment for a built-in name or a user map, from a small LRU cache.
  api::Expected<std::shared_ptr<PrefilteredEnvironment>> environment(
      const std::string& name, const std::shared_ptr<const EnvironmentImage>& custom,
      const api::Quality& quality) {
    const PrefilterSettings settings = prefilter_settings(quality);
    const std::string key = (custom ? custom->key : "builtin:" + name) + "|" + settings.key();
    std::lock_guard<std::mutex> lock(env_mutex_);
    for (auto it = env_cache_.begin(); it != env_cache_.end(); ++it)
      if (it->first == key) {
        env_cache_.splice(env_cache_.begin(), env_cache_, it);
        return env_cache_.front().second;
      }
    std::shared_ptr<const EnvironmentImage> image = custom ? custom : builtin_image(name);
    if (!image)
      return api::make_error(api::ErrorCode::InvalidOption,
                             "environment: '" + name + "' is not a built-in environment",
                             "environment");
    auto pre = prefilter_environment(*device_, *image, settings);
    if (!pre) return pre.error();
    env_cache_.emplace_front(key, std::make_shared<PrefilteredEnvironment>(std::move(*pre)));
    if (env_cache_.size() > kEnvironmentCacheSize) env_cache_.pop_back();
    return env_cache_.front().second;
  }

  // Built-in maps are baked once (on the CPU) and kept: prefilter variants reuse them.
  std::shared_ptr<const EnvironmentImage> builtin_image(const std::string& name) {
    auto& slot = builtin_images_[name];
    if (!slot) slot = make_builtin_environment(name);
    return slot;
  }

  std::unique_ptr<Device> device_;
  std::unique_ptr<Buffer> lut_;
  std::mutex sheen_mutex_;
  std::unique_ptr<Buffer> sheen_lut_;  // built on first use (sheen_binding)
  std::mutex env_mutex_;
  std::list<std::pair<std::string, std::shared_ptr<PrefilteredEnvironment>>> env_cache_;
  std::map<std::string, std::shared_ptr<const EnvironmentImage>> builtin_images_;
};

}  // namespace

api::Expected<std::unique_ptr<Renderer>> create_vulkan_renderer(const RendererConfig& config) {
  return VulkanRenderer::create(config);
}

}  // namespace swatchd::compute
