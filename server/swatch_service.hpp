// One request, transport-free: upload + options -> encoded swatch response. Both front doors
// (the HTTP server and `swatchd render`) call this; neither touches Vulkan.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "api/error.hpp"
#include "api/gltf_upload.hpp"
#include "api/limits.hpp"
#include "api/options.hpp"
#include "api/plan.hpp"
#include "compute/renderer.hpp"

namespace swatchd::server {

struct ServiceConfig {
  api::Limits limits;
  std::string environment_dir;  // --env-dir: named .hdr/.exr maps users may select by file stem
  // --result-cache-dir: rendered answers kept across restarts (server/result_cache.hpp)
  std::string result_cache_dir;
};

// Told as a request's swatches are rendered: (done, total), done from 0 up to total. Empty: no one
// asks. With one, a split-sum request without transmission (whose swatches render alike alone
// or together, server/scheduler's batch_coalescible) renders in up to kProgressParts dispatches,
// so that done counts up while it runs; any other request tells 0 and then total.
using RenderProgress = std::function<void(int done, int total)>;
inline constexpr int kProgressParts = 8;

struct SwatchRequest {
  api::Upload upload;
  api::Params params;                            // query string / CLI flags
  std::optional<std::string> environment_bytes;  // multipart part "environment" (.hdr / .exr)
};

struct Timings {
  double queue_ms = 0;  // waiting for the device (the render gate or the scheduler's queue)
  double parse_ms = 0, render_ms = 0, tonemap_ms = 0, encode_ms = 0;
};

// What a render counted, for the access log and /metrics (server/observer.hpp).
struct RenderStats {
  int swatches = 0;
  std::string preset;  // the quality preset the options started from
  int variants_compiled = 0;
  double compile_ms = 0;
  int environment_hits = 0, environment_misses = 0;  // the renderer's prefiltered environments
};

// Everything rendered for a request, before the response is assembled.
struct RenderedSwatches {
  api::SwatchOptions options;
  api::Asset asset;
  api::SwatchPlan plan;
  compute::RenderResult images;
  Timings timings;
};

struct SwatchResponse {
  std::string body;
  std::string content_type;
  // Headers built only from values the service computed (numbers, stable codes): never a copy of
  // request text, so no header splitting is possible.
  std::vector<std::pair<std::string, std::string>> headers;
  api::Warnings warnings;
  Timings timings;
  RenderStats stats;
};

class SwatchService {
 public:
  SwatchService(compute::Renderer& renderer, ServiceConfig config);

  api::Expected<RenderedSwatches> render(const SwatchRequest& request,
                                         const RenderProgress& progress = {});
  api::Expected<SwatchResponse> handle(const SwatchRequest& request,
                                       const RenderProgress& progress = {});

  // Encodes one swatch (index into plan.swatches) or the whole sheet in the request's format.
  api::Expected<std::string> encode_swatch(const RenderedSwatches& r, std::size_t index) const;
  api::Expected<std::string> encode_sheet(const RenderedSwatches& r) const;

  nlohmann::json info() const;  // GET /v1/info
  const ServiceConfig& config() const { return config_; }
  compute::DeviceInfo device_info() const { return renderer_.device_info(); }

 private:
  // Sets the lighting of `settings` (compute::RenderSettings::environment) from the options.
  api::Status resolve_environment(const api::SwatchOptions& options, const SwatchRequest& request,
                                  compute::RenderSettings& settings) const;

  // The batch in one dispatch, or in parts telling `progress` (see RenderProgress).
  api::Expected<compute::RenderResult> render_batch(
      const compute::RenderBatch& batch, std::optional<std::chrono::steady_clock::time_point> end,
      const RenderProgress& progress);

  compute::Renderer& renderer_;
  ServiceConfig config_;
};

// Server-Timing header value (W3C): "parse;dur=1.2, render;dur=3.4, ...".
std::string server_timing(const Timings& t);

}  // namespace swatchd::server
