// GET /metrics: swatchd's Prometheus metrics (text format 0.0.4), kept in a prometheus-cpp
// registry and serialised by its TextSerializer; served by our own HTTP server (server/routes),
// not by prometheus-cpp's civetweb exposer, so /metrics shares the port, guards and access log of
// every other route. The names and what they count are listed in docs/observability.md. Every
// method is thread-safe; labels come only from fixed sets (route patterns, status codes, preset
// names).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

namespace swatchd::server {

class Metrics {
 public:
  Metrics();
  ~Metrics();
  Metrics(const Metrics&) = delete;
  Metrics& operator=(const Metrics&) = delete;

  // One answered request: `route` is a pattern of kRoutes ("static" for the page's files,
  // "none" for a path no route has), never the request's own path.
  void request(std::string_view route, int status, double seconds, std::size_t bytes_in,
               std::size_t bytes_out);

  enum class Stage { QueueWait, Render, Encode };
  void stage(Stage stage, double seconds);        // one render's time in one stage
  void swatches(std::string_view preset, int n);  // swatches rendered under a quality preset
  void variant_compiles(int n, double seconds);   // kernels compiled, and the time it took
  void environment_cache(int hits, int misses);   // prefiltered-environment lookups

  // Renders running and waiting right now, read at scrape time (RenderRunner::load).
  struct Load {
    int in_flight = 0, queued = 0;
    std::uint64_t worker_resident_bytes = 0;  // the render workers' resident memory, summed
  };
  // Every metric in the text format, with the gauges (load, process RSS) taken now.
  std::string scrape(const Load& load);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Prometheus' text format media type, the Content-Type of GET /metrics.
inline constexpr const char* kMetricsContentType = "text/plain; version=0.0.4; charset=utf-8";

}  // namespace swatchd::server
