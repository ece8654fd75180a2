#include "server/metrics.hpp"

#include <unistd.h>

#include <cstdio>
#include <string>

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>

#include "api/quality.hpp"
#include "server/worker_process.hpp"

namespace swatchd::server {
namespace {

namespace prom = prometheus;

// Seconds, from a cached /healthz (about a millisecond) to a reference-quality sheet (minutes).
const prom::Histogram::BucketBoundaries& duration_buckets() {
  static const prom::Histogram::BucketBoundaries b = {
      0.001, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 0.5, 1, 2.5, 5, 10, 30, 60, 120, 300};
  return b;
}

prom::Histogram& histogram(prom::Registry& r, const char* name, const char* help) {
  return prom::BuildHistogram().Name(name).Help(help).Register(r).Add({}, duration_buckets());
}

prom::Counter& counter(prom::Registry& r, const char* name, const char* help) {
  return prom::BuildCounter().Name(name).Help(help).Register(r).Add({});
}

prom::Gauge& gauge(prom::Registry& r, const char* name, const char* help) {
  return prom::BuildGauge().Name(name).Help(help).Register(r).Add({});
}

}  // namespace

struct Metrics::Impl {
  prom::Registry registry;
  prom::Family<prom::Counter>& requests =
      prom::BuildCounter()
          .Name("swatchd_http_requests_total")
          .Help("HTTP requests answered, by route pattern and status code")
          .Register(registry);
  prom::Family<prom::Histogram>& request_seconds =
      prom::BuildHistogram()
          .Name("swatchd_http_request_duration_seconds")
          .Help("Time from the first byte read to the last byte written, by route")
          .Register(registry);
  prom::Counter& bytes_in = counter(registry, "swatchd_http_received_bytes_total",
                                    "Bytes read from clients: request lines, headers and bodies");
  prom::Counter& bytes_out = counter(registry, "swatchd_http_sent_bytes_total",
                                     "Bytes written to clients: status lines, headers and bodies");
  prom::Histogram& queue_wait = histogram(registry, "swatchd_render_queue_wait_seconds",
                                          "Time a render waited for the device, per request");
  prom::Histogram& render = histogram(
      registry, "swatchd_render_seconds",
      "Time a request's swatches took on the device: preparation, kernels and tone mapping");
  prom::Histogram& encode = histogram(registry, "swatchd_encode_seconds",
                                      "Time encoding a request's images (PNG, EXR or JSON)");
  prom::Family<prom::Counter>& swatches =
      prom::BuildCounter()
          .Name("swatchd_swatches_rendered_total")
          .Help("Swatches rendered (materials x IORs), by quality preset")
          .Register(registry);
  prom::Counter& compiles = counter(registry, "swatchd_variant_compiles_total",
                                    "Shader variants compiled (GLSL to a Vulkan pipeline)");
  prom::Counter& compile_seconds = counter(registry, "swatchd_variant_compile_seconds_total",
                                           "Time spent compiling shader variants");
  prom::Counter& env_hits = counter(registry, "swatchd_environment_cache_hits_total",
                                    "Renders whose prefiltered environment was cached");
  prom::Counter& env_misses = counter(registry, "swatchd_environment_cache_misses_total",
                                      "Renders that had to prefilter their environment");
  prom::Gauge& queued =
      gauge(registry, "swatchd_render_queue_depth", "Renders waiting for the device right now");
  prom::Gauge& in_flight =
      gauge(registry, "swatchd_renders_in_flight", "Renders running on the device right now");
  prom::Gauge& rss =
      gauge(registry, "process_resident_memory_bytes", "Resident memory of the HTTP process");
  prom::Gauge& worker_rss = gauge(registry, "swatchd_worker_resident_memory_bytes",
                                  "Resident memory of the render worker processes, summed");
};

Metrics::Metrics() : impl_(std::make_unique<Impl>()) {
  // Every preset's series exists from the start, so that a rate over it is 0, not absent.
  for (const api::Quality& q : api::quality_presets()) impl_->swatches.Add({{"preset", q.preset}});
}
Metrics::~Metrics() = default;

void Metrics::request(std::string_view route, int status, double seconds, std::size_t bytes_in,
                      std::size_t bytes_out) {
  const std::string r(route);
  impl_->requests.Add({{"route", r}, {"status", std::to_string(status)}}).Increment();
  impl_->request_seconds.Add({{"route", r}}, duration_buckets()).Observe(seconds);
  impl_->bytes_in.Increment(static_cast<double>(bytes_in));
  impl_->bytes_out.Increment(static_cast<double>(bytes_out));
}

void Metrics::stage(Stage stage, double seconds) {
  switch (stage) {
    case Stage::QueueWait:
      impl_->queue_wait.Observe(seconds);
      return;
    case Stage::Render:
      impl_->render.Observe(seconds);
      return;
    case Stage::Encode:
      impl_->encode.Observe(seconds);
      return;
  }
}

void Metrics::swatches(std::string_view preset, int n) {
  if (n > 0) impl_->swatches.Add({{"preset", std::string(preset)}}).Increment(n);
}

void Metrics::variant_compiles(int n, double seconds) {
  if (n > 0) impl_->compiles.Increment(n);
  if (seconds > 0) impl_->compile_seconds.Increment(seconds);
}

void Metrics::environment_cache(int hits, int misses) {
  if (hits > 0) impl_->env_hits.Increment(hits);
  if (misses > 0) impl_->env_misses.Increment(misses);
}

std::string Metrics::scrape(const Load& load) {
  impl_->queued.Set(load.queued);
  impl_->in_flight.Set(load.in_flight);
  impl_->rss.Set(static_cast<double>(resident_bytes(::getpid())));
  impl_->worker_rss.Set(static_cast<double>(load.worker_resident_bytes));
  return prom::TextSerializer().Serialize(impl_->registry.Collect());
}

}  // namespace swatchd::server
