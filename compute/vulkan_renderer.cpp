// The Vulkan implementation of compute::Renderer.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <list>
#include <map>
#include <mutex>

#include "compute/environment.hpp"
#include "compute/gpu_types.hpp"
#include "compute/renderer.hpp"
#include "compute/vulkan_device.hpp"

namespace swatchd::compute {
namespace {

constexpr int kLutSize = 65;          // grid points per axis: roughness 0.25, 0.5 ... fall on it
constexpr int kLutSamples = 2048;
constexpr int kAaGrid = 1;            // analytic silhouette coverage (2+ = supersampling)
constexpr std::size_t kMaxDispatchBytes = 64u << 20;  // per output buffer (lavapipe: 128 MiB range)
constexpr std::size_t kEnvironmentCacheSize = 8;

struct SwatchPush {
  std::int32_t size, job_base, background, aa_grid;
};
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

float srgb_decode(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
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
  return g;
}

class VulkanRenderer final : public Renderer {
 public:
  static api::Expected<std::unique_ptr<Renderer>> create(const RendererConfig& config) {
    auto device = Device::create(config.device_substring);
    if (!device) return device.error();
    std::unique_ptr<VulkanRenderer> r(new VulkanRenderer(std::move(*device)));
    if (auto s = r->build_lut(); !s) return s.error();
    // Warm the default environment so the first request does not pay for its prefilter.
    if (auto e = r->environment("studio", nullptr); !e) return e.error();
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

    auto env_or = environment(s.environment, s.custom_environment);
    if (!env_or) return env_or.error();
    const std::shared_ptr<PrefilteredEnvironment> env = *env_or;
    Defines defines = {{s.model == api::Model::Physical ? "MODEL_PHYSICAL" : "MODEL_GLTF", "1"},
                            {"LUT_SIZE", std::to_string(kLutSize)}};
    auto swatch = device_->kernel("swatch.comp", defines, 5, sizeof(SwatchPush));
    if (!swatch) return swatch.error();
    auto tonemap = device_->kernel("tonemap.comp", {}, 2, sizeof(TonemapPush));
    if (!tonemap) return tonemap.error();

    const std::size_t n = batch.jobs.size();
    const std::size_t pixels = std::size_t(s.size) * s.size;
    auto materials = device_->create_buffer(n * sizeof(GpuMaterial));
    if (!materials) return materials.error();
    for (std::size_t i = 0; i < n; ++i)
      (*materials)->as<GpuMaterial>()[i] = to_gpu(batch.jobs[i]);

    // Split into as few dispatches as the buffer range and workgroup-count limits allow.
    const DeviceInfo& info = device_->info();
    const std::size_t range = std::min<std::size_t>(kMaxDispatchBytes, info.max_storage_buffer_range);
    const std::size_t per_chunk = std::max<std::size_t>(
        1, std::min<std::size_t>({range / (pixels * 16), info.max_workgroup_count_z, n}));

    const bool matte = s.background.kind == api::Background::Kind::Transparent ||
                       s.background.kind == api::Background::Kind::Color;
    const int background = s.background.kind == api::Background::Kind::Checker       ? 0
                           : s.background.kind == api::Background::Kind::Environment ? 1
                                                                                     : 2;
    struct Chunk {
      std::size_t first, count;
      std::unique_ptr<Buffer> linear, display;
    };
    std::vector<Chunk> chunks;
    std::vector<Dispatch> render_pass, tonemap_pass;
    for (std::size_t first = 0; first < n; first += per_chunk) {
      Chunk c{first, std::min(per_chunk, n - first), nullptr, nullptr};
      auto linear = device_->create_buffer(c.count * pixels * 16);
      if (!linear) return linear.error();
      c.linear = std::move(*linear);
      if (s.want_display) {
        auto display = device_->create_buffer(c.count * pixels * 4);
        if (!display) return display.error();
        c.display = std::move(*display);
      }
      const std::uint32_t groups = std::uint32_t((s.size + 7) / 8);
      render_pass.push_back({*swatch,
                             {materials->get(), c.linear.get(), env->texels.get(),
                              env->layout.get(), lut_.get()},
                             push_bytes(SwatchPush{s.size, int(first), background, kAaGrid}),
                             groups, groups, std::uint32_t(c.count)});
      if (s.want_display) {
        const std::uint32_t count = std::uint32_t(c.count * pixels);
        const std::uint32_t rows = (count + 256u * 1024u - 1) / (256u * 1024u);
        TonemapPush push{};
        if (s.background.kind == api::Background::Kind::Color)
          for (int i = 0; i < 3; ++i) push.matte_color[i] = srgb_decode(s.background.srgb[i]);
        push.count = count;
        push.row_pitch = 256u * 1024u;
        push.tonemap = s.tonemap == api::Tonemap::PbrNeutral ? 0 : s.tonemap == api::Tonemap::Aces ? 1 : 2;
        push.matte = !matte ? 0 : s.background.kind == api::Background::Kind::Transparent ? 1 : 2;
        tonemap_pass.push_back({*tonemap, {c.linear.get(), c.display.get()}, push_bytes(push),
                                1024u, rows, 1u});
      }
      chunks.push_back(std::move(c));
    }

    RenderResult result;
    result.prepare_ms = ms_since(t_prepare);
    const auto t_render = std::chrono::steady_clock::now();
    if (auto st = device_->run(render_pass); !st) return st.error();
    result.render_ms = ms_since(t_render);
    result.dispatches = int(render_pass.size());
    if (s.want_display) {
      const auto t_tonemap = std::chrono::steady_clock::now();
      if (auto st = device_->run(tonemap_pass); !st) return st.error();
      result.tonemap_ms = ms_since(t_tonemap);
      result.dispatches += int(tonemap_pass.size());
    }

    for (const Chunk& c : chunks) {
      for (std::size_t j = 0; j < c.count; ++j) {
        if (s.want_linear) {
          LinearImage li{s.size, s.size, {}};
          const float* src = c.linear->as<float>() + j * pixels * 4;
          li.rgba.assign(src, src + pixels * 4);
          result.linear.push_back(std::move(li));
        }
        if (s.want_display) {
          DisplayImage di{s.size, s.size, {}};
          const std::uint8_t* d = c.display->as<std::uint8_t>() + j * pixels * 4;
          di.rgba.assign(d, d + pixels * 4);
          result.display.push_back(std::move(di));
        }
      }
    }
    return result;
  }

 private:
  explicit VulkanRenderer(std::unique_ptr<Device> device) : device_(std::move(device)) {}

  api::Status build_lut() {
    auto kernel = device_->kernel("brdf_lut.comp", {}, 1, sizeof(LutPush));
    if (!kernel) return kernel.error();
    auto lut = device_->create_buffer(std::size_t(kLutSize) * kLutSize * 16);
    if (!lut) return lut.error();
    lut_ = std::move(*lut);
    const std::uint32_t groups = (kLutSize + 7) / 8;
    return device_->run({{*kernel, {lut_.get()}, push_bytes(LutPush{kLutSize, kLutSamples}),
                          groups, groups, 1}});
  }

  // The prefiltered environment for a built-in name or a user map, from a small LRU cache.
  api::Expected<std::shared_ptr<PrefilteredEnvironment>> environment(
      const std::string& name, const std::shared_ptr<const EnvironmentImage>& custom) {
    const PrefilterSettings settings;
    const std::string key = (custom ? custom->key : "builtin:" + name) + "|" + settings.key();
    std::lock_guard<std::mutex> lock(env_mutex_);
    for (auto it = env_cache_.begin(); it != env_cache_.end(); ++it)
      if (it->first == key) {
        env_cache_.splice(env_cache_.begin(), env_cache_, it);
        return env_cache_.front().second;
      }
    std::shared_ptr<const EnvironmentImage> image = custom ? custom : make_builtin_environment(name);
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

  std::unique_ptr<Device> device_;
  std::unique_ptr<Buffer> lut_;
  std::mutex env_mutex_;
  std::list<std::pair<std::string, std::shared_ptr<PrefilteredEnvironment>>> env_cache_;
};

}  // namespace

api::Expected<std::unique_ptr<Renderer>> create_vulkan_renderer(const RendererConfig& config) {
  return VulkanRenderer::create(config);
}

}  // namespace swatchd::compute
