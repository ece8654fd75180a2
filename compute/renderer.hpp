// The whole contract of compute/: a validated batch of swatch jobs in, linear float images (and
// their tone-mapped 8-bit form) or an error out. Vulkan, shaders, pipelines and environments are
// private to compute/; server/ and the CLI only see this header.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "api/error.hpp"
#include "api/material.hpp"
#include "api/options.hpp"
#include "api/quality.hpp"

namespace swatchd::compute {

// An equirectangular, linear RGB radiance map, row 0 up. A map given as custom_environment or
// environment_file is read in the Khronos sample viewer's convention (u = 0.5 + atan2(z, x) / 2pi:
// u = 0.5 looks along +X); the built-ins are baked in equirect.glsl's own (docs/rendering.md).
struct EnvironmentImage {
  int width = 0, height = 0;
  std::vector<float> rgb;  // width * height * 3
  std::string key;         // identifies the content for the prefilter cache (e.g. a hash)
};

// A map the renderer reads itself, and only on a miss of its environment cache: a map of
// --env-dir. `key` names the file's content (name, size, modification time), so a request whose
// map is cached reads nothing. Decoding is server/'s (RendererConfig::load_environment_file).
struct EnvironmentFile {
  std::string path, key;
  int max_side = 0;  // decode limit, api::Limits::max_environment_side
};
using EnvironmentFileLoader =
    std::function<api::Expected<std::shared_ptr<const EnvironmentImage>>(const EnvironmentFile&)>;

// A decoded texture for the swatch shaders: 8-bit RGBA as stored in the image (sRGB-encoded or
// linear data: the slot that samples it decides, api::texture_slot_is_srgb), level 0 only; the
// renderer builds the mip chain. The sampler is glTF's (codes per the glTF spec: 9728 NEAREST,
// 9729 LINEAR, 9984..9987 mipmap modes; wrap 33071 CLAMP_TO_EDGE, 33648 MIRRORED_REPEAT,
// 10497 REPEAT).
struct TextureImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4
  int mag_filter = 9729, min_filter = 9987;
  int wrap_s = 10497, wrap_t = 10497;
  bool srgb = false;  // decoded for a colour slot: mips are averaged in linear light
};

struct SwatchJob {
  // Texture slots index RenderBatch::textures (not glTF textures): the server resolves them,
  // and a slot whose image is unavailable is cleared (texture = -1) with a warning.
  api::Material material;
  double ior = api::kDefaultIor;  // resolved; 0 = the infinite-IOR mode
};

struct RenderSettings {
  int size = 256;
  api::Model model = api::Model::Physical;
  api::Background background;
  api::Tonemap tonemap = api::Tonemap::PbrNeutral;
  bool want_display = true;  // produce the tone-mapped 8-bit sRGB images
  bool want_linear = true;   // return the linear float images (EXR output, tests)
  // The lighting: a built-in map by name, else an uploaded map (decoded), else an --env-dir map
  // (read by the renderer on a cache miss). environment_key() names it.
  std::string environment = "studio";
  std::shared_ptr<const EnvironmentImage> custom_environment;
  std::optional<EnvironmentFile> environment_file;
  // Degrees about +Y the environment is turned by (a light at +Z goes to +X at 90), finite.
  double environment_rotation = 0;
  api::Quality quality;          // integrator, samples, anti-aliasing, environment, precision
  bool want_truncation = false;  // split sum: return RenderResult::truncation per pixel
  // Benchmarks only: render every job with the all-features kernel (an "ubershader", what the
  // per-material variants save; tests/bench/bench_variants.cpp).
  bool all_features = false;
  // Tests and benchmarks only: false makes every swatch look the environment up itself, not in
  // the per-pixel table plain swatches share (compute/environment_table.hpp).
  bool environment_table = true;
};

struct RenderBatch {
  std::vector<SwatchJob> jobs;
  RenderSettings settings;
  std::vector<TextureImage> textures;  // what the jobs' texture slots index
  // A render whose next dispatch would end past this stops before it, with DeadlineExceeded
  // (Monte Carlo runs as many short dispatches; docs/scheduler.md).
  std::chrono::steady_clock::time_point deadline = std::chrono::steady_clock::time_point::max();
};

struct LinearImage {
  int width = 0, height = 0;
  std::vector<float> rgba;  // scene-referred, premultiplied alpha
};

struct DisplayImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // tone-mapped, sRGB-encoded, straight alpha
};

struct RenderResult {
  std::vector<LinearImage> linear;    // one per job, in job order, when want_linear
  std::vector<DisplayImage> display;  // one per job when want_display, else empty
  double render_ms = 0, tonemap_ms = 0, prepare_ms = 0;
  int dispatches = 0;
  int samples = 1;  // Monte Carlo samples per pixel taken (1 for split sum)
  // The shader variants (compute/features.hpp feature keys, "" = plain) the batch used, in
  // sorted order, and how many kernels this render had to compile (0: all were cached).
  std::vector<std::string> variants;
  std::vector<std::string> job_variants;  // the variant of each job, in job order
  int variants_compiled = 0;
  double compile_ms = 0;  // the time those compiles took, inside render_ms
  // The prefiltered environment: 1 hit or 1 miss (a miss read and prefiltered it).
  int environment_hits = 0, environment_misses = 0;
  // Set by a scheduler in front of the renderer: the time this request waited for its dispatch.
  double queue_ms = 0;
  // Split sum, transmissive materials: the radiance a white furnace would lose to the truncated
  // interior bounces (transmission.glsl), the largest pixel of each job (0 for opaque ones,
  // and for Monte Carlo, which does not measure it), and per pixel when want_truncation.
  std::vector<float> truncation_max;
  std::vector<std::vector<float>> truncation;
  // Monte Carlo (2+ batches): standard error of the pixel means relative to max(mean, 0.05),
  // root mean square over the pixels (what target_error bounds) and the largest.
  double std_error_rms = 0, std_error_max = 0;
  // Monte Carlo, per job in job order: the samples per pixel it took (with a target error, each
  // swatch stops on its own) and its own RMS relative standard error (0 with one batch).
  std::vector<int> job_samples;
  std::vector<double> job_std_error;
};

struct DeviceInfo {
  std::string device_name, driver_name, driver_info, api_version;
  std::uint32_t max_workgroup_count_z = 0;
  std::uint64_t max_storage_buffer_range = 0;
  bool shader_float64 = false;
};

class Renderer {
 public:
  virtual ~Renderer() = default;
  // Thread-safe; batches are rendered one at a time on the device.
  virtual api::Expected<RenderResult> render(const RenderBatch& batch) = 0;
  // With a deadline: a renderer that can end a render early (the scheduler, the worker pool)
  // answers deadline_exceeded by then; an in-process one ignores it.
  virtual api::Expected<RenderResult> render(const RenderBatch& batch,
                                             std::chrono::steady_clock::time_point /*deadline*/) {
    return render(batch);
  }
  virtual DeviceInfo device_info() const = 0;
  virtual std::vector<std::string> builtin_environments() const = 0;
};

// What identifies a batch's lighting: the environment cache's key, and what batches share.
inline std::string environment_key(const RenderSettings& s) {
  if (s.custom_environment) return s.custom_environment->key;
  if (s.environment_file) return s.environment_file->key;
  return "builtin:" + s.environment;
}

inline constexpr std::size_t kDefaultIdleBufferBytes = std::size_t(384) << 20;
// The idle-buffer bound for a worker whose resident memory is capped at `limit_mb` (0: no cap).
inline std::size_t idle_buffer_bytes_for(std::uint64_t limit_mb) {
  constexpr std::uint64_t kUncappedFromMb = (kDefaultIdleBufferBytes >> 20) * 4;
  if (limit_mb == 0 || limit_mb >= kUncappedFromMb) return kDefaultIdleBufferBytes;
  return std::size_t(limit_mb << 20) / 4;
}

struct RendererConfig {
  std::string device_substring;  // SWATCHD_VK_DEVICE: choose the device whose name contains it
  EnvironmentFileLoader load_environment_file;  // reads RenderSettings::environment_file
  std::string cache_dir;  // SWATCHD_PIPELINE_CACHE_DIR: compiled pipelines, tables ("" = none)
  std::string seed_dir;   // SWATCHD_SEED_DIR: the same files made at build time, read-only
  // What the device keeps of freed buffers for later requests: kDefaultIdleBufferBytes, or a
  // quarter of the worker's resident limit (idle_buffer_bytes_for), so that a worker is not
  // killed for what it keeps idle.
  std::size_t max_idle_buffer_bytes = kDefaultIdleBufferBytes;
};

api::Expected<std::unique_ptr<Renderer>> create_vulkan_renderer(const RendererConfig& config);

}  // namespace swatchd::compute
