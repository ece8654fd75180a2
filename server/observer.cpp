#include "server/observer.hpp"

#include <chrono>
#include <memory>
#include <string>
#include <type_traits>

#include <nlohmann/json.hpp>

#include "server/problem.hpp"
#include "server/request_id.hpp"
#include "server/routes.hpp"

namespace swatchd::server {
namespace {

using Clock = std::chrono::steady_clock;

struct Active {
  RequestRecord record;
  Clock::time_point start;
  Metrics* metrics = nullptr;
};
// One request per connection and one connection per thread at a time (server/connection).
// A plain pointer, owned by begin() and end() or abandon(): a thread_local with a destructor
// registers it at the thread's first use (__cxa_thread_atexit), which takes the dynamic loader's
// lock, and a first request then waited for the whole load of the image codecs module (0.3-0.4 s,
// in about a third of cold starts: the module loads as the workers turn ready).
thread_local Active* t_active = nullptr;
static_assert(std::is_trivially_destructible_v<decltype(t_active)>);

void set_header(httplib::Response& res, const char* name, const std::string& value) {
  res.headers.erase(name);
  res.set_header(name, value);
}

// "request_id" into a problem+json body, and a Content-Length that matches it again.
void add_request_id(httplib::Response& res, const std::string& id) {
  if (res.get_header_value("Content-Type") != kProblemContentType) return;
  nlohmann::json body = nlohmann::json::parse(res.body, nullptr, false);
  if (!body.is_object()) return;
  body["request_id"] = id;
  res.body = body.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (res.has_header("Content-Length"))
    set_header(res, "Content-Length", std::to_string(res.body.size()));
}

double seconds(double ms) {
  return ms / 1000.0;
}

// What a render did, counted the moment it is known: before its answer is written, so a scrape
// that follows the answer always sees it.
void count_render(Metrics& metrics, const Timings& t, const RenderStats& stats) {
  metrics.stage(Metrics::Stage::QueueWait, seconds(t.queue_ms));
  metrics.stage(Metrics::Stage::Render, seconds(t.render_ms + t.tonemap_ms));
  metrics.stage(Metrics::Stage::Encode, seconds(t.encode_ms));
  metrics.swatches(stats.preset, stats.swatches);
  metrics.variant_compiles(stats.variants_compiled, seconds(stats.compile_ms));
  metrics.environment_cache(stats.environment_hits, stats.environment_misses);
}

}  // namespace

const char* route_label(std::string_view path) {
  const Route* r = find_route(path);
  if (r == nullptr) return "none";
  return *r->path == '\0' ? "static" : r->path;
}

void record_render(const SwatchResponse& response) {
  if (!t_active) return;
  RequestRecord& r = t_active->record;
  r.rendered = true;
  r.timings = response.timings;
  r.stats = response.stats;
  r.warnings.clear();
  for (const auto& w : response.warnings) r.warnings.push_back(w.code);
  if (t_active->metrics != nullptr) count_render(*t_active->metrics, r.timings, r.stats);
}

void count_job_render(Metrics& metrics, const SwatchResponse& response) {
  count_render(metrics, response.timings, response.stats);
}

void RequestObserver::install(httplib::Server& svr) {
  // Runs for every answer httplib writes, its own errors included, after the error handler.
  svr.set_post_routing_handler([](const httplib::Request& req, httplib::Response& res) {
    const std::string id = request_id_for(req);
    set_header(res, kRequestIdHeader, id);
    add_request_id(res, id);
    if (t_active) t_active->record.id = id;
  });
  svr.set_logger([](const httplib::Request& req, const httplib::Response& res) {
    if (!t_active) return;
    RequestRecord& r = t_active->record;
    r.status = res.status;
    r.method = req.method;
    r.route = route_label(req.path);
  });
}

void RequestObserver::begin() {
  t_active = new Active();  // freed by end() or abandon()
  t_active->record.time = std::chrono::system_clock::now();
  t_active->start = Clock::now();
  t_active->metrics = &metrics_;
}

void RequestObserver::end(std::size_t bytes_in, std::size_t bytes_out) {
  if (!t_active) return;
  const std::unique_ptr<Active> active(t_active);
  t_active = nullptr;
  RequestRecord r = std::move(active->record);
  const Clock::time_point start = active->start;
  if (r.status == 0) return;  // the connection closed before a request arrived
  r.bytes_in = bytes_in;
  r.bytes_out = bytes_out;
  r.total_ms = std::chrono::duration<double, std::milli>(Clock::now() - start).count();
  metrics_.request(r.route, r.status, seconds(r.total_ms), bytes_in, bytes_out);
  if (log_ != nullptr) log_->write(r);
}

void RequestObserver::abandon() {
  delete t_active;
  t_active = nullptr;
}

}  // namespace swatchd::server
