#include "server/http_server.hpp"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <thread>
#include <utility>

#include "server/connection.hpp"
#include "server/guards.hpp"
#include "server/job_routes.hpp"
#include "server/metrics.hpp"
#include "server/observer.hpp"
#include "server/redis_job_store.hpp"
#include "server/render_gate.hpp"
#include "server/reply.hpp"
#include "server/result_cache_key.hpp"
#include "server/routes.hpp"

namespace swatchd::server {
namespace {

ConnectionConfig connection_config(const HttpConfig& c, ConnectionObserver& observer) {
  ConnectionConfig cc;
  cc.observer = &observer;
  cc.read_timeout = c.read_timeout;
  cc.write_timeout = c.write_timeout;
  cc.request_read_deadline = c.request_read_deadline;
  cc.linger_timeout = c.linger_timeout;
  cc.worker_threads = c.worker_threads > 0
                          ? static_cast<std::size_t>(c.worker_threads)
                          : static_cast<std::size_t>(std::max(1, c.max_concurrent_renders) +
                                                     std::max(0, c.max_queued) + 4);
  cc.max_pending_connections = static_cast<std::size_t>(std::max(1, c.max_pending_connections));
  return cc;
}

MemoryJobStoreConfig job_store_config(const HttpConfig& c) {
  MemoryJobStoreConfig j = c.jobs;
  if (j.threads <= 0) j.threads = std::max(1, c.max_concurrent_renders);
  return j;
}

// The in-memory store, or the Redis one when the config names a (valid) URL.
// A replica takes shared jobs only while its runner can render (its workers are up).
std::unique_ptr<JobStore> make_job_store(const HttpConfig& c, JobRunner runner,
                                         const RenderRunner& renderer) {
  if (!c.redis_url.empty()) {
    if (auto address = parse_redis_url(c.redis_url))
      return std::make_unique<RedisJobStore>(*address, std::move(runner), job_store_config(c),
                                             [&renderer] { return renderer.ready(); });
    std::fprintf(stderr, "swatchd: %s; jobs stay in memory\n", "SWATCHD_REDIS_URL is invalid");
  }
  return std::make_unique<MemoryJobStore>(std::move(runner), job_store_config(c));
}

ResultCacheConfig result_cache_config(const ServiceConfig& s) {
  return {s.limits.result_cache_bytes, s.result_cache_dir, s.limits.result_cache_disk_bytes};
}

}  // namespace

struct HttpServer::Impl {
  Impl(SwatchService& s, HttpConfig c, RenderRunner* external)
      : service(s),
        config(std::move(c)),
        access_log(config.access_log_sink),
        observer(metrics, config.access_log ? &access_log : nullptr),
        svr(connection_config(config, observer)),
        own_runner(external
                       ? nullptr
                       : std::make_unique<GatedRunner>(service, config.max_concurrent_renders,
                                                       config.max_queued, config.max_queue_wait)),
        runner(external ? *external : *own_runner),
        reply(config.retry_after_seconds),
        result_cache(result_cache_config(service.config())),
        results(result_cache, renderer_version(service.device_info()), service.config()),
        jobs(
            make_job_store(config, job_runner(runner, &results, jobs_stopping, &metrics), runner)) {
    const std::size_t body_limit = service.config().limits.max_body_bytes;
    svr.set_payload_max_length(body_limit);
    install_guards(svr, reply, body_limit, config.auth);
    install_routes(svr, RouteContext{service, runner, ready, reply, metrics, &results, jobs.get()});
    observer.install(svr);
  }
  ~Impl() {
    jobs_stopping = true;  // a job waiting for room in the render queue gives up
    jobs.reset();          // before the runner and the cache it renders through
  }

  SwatchService& service;
  HttpConfig config;
  Metrics metrics;
  AccessLog access_log;
  RequestObserver observer;
  OneShotServer svr;
  std::unique_ptr<GatedRunner> own_runner;
  RenderRunner& runner;
  Reply reply;
  ResultCache result_cache;
  CachedSwatches results;
  std::atomic<bool> jobs_stopping{false};
  std::unique_ptr<JobStore> jobs;
  std::atomic<bool> ready{true};
  std::atomic<bool> stop_requested{false}, listen_active{false}, listen_done{false};
  std::atomic<int> port{-1};
};

HttpServer::HttpServer(SwatchService& service, HttpConfig config)
    : impl_(std::make_unique<Impl>(service, std::move(config), nullptr)) {}

HttpServer::HttpServer(SwatchService& service, HttpConfig config, RenderRunner& runner)
    : impl_(std::make_unique<Impl>(service, std::move(config), &runner)) {}

HttpServer::~HttpServer() {
  stop();
}

bool HttpServer::bind_to_port(const std::string& host, int port) {
  if (port == 0) {
    const int bound = impl_->svr.bind_to_any_port(host);
    if (bound <= 0) return false;
    impl_->port = bound;
  } else {
    if (!impl_->svr.bind_to_port(host, port)) return false;
    impl_->port = port;
  }
  return impl_->svr.raise_backlog();
}

bool HttpServer::listen_after_bind() {
  impl_->listen_active = true;
  if (impl_->stop_requested) {
    impl_->listen_done = true;
    return false;
  }
  const bool ok = impl_->svr.listen_after_bind();
  impl_->listen_done = true;
  return ok;
}

bool HttpServer::listen(const std::string& host, int port) {
  if (!bind_to_port(host, port)) return false;
  return listen_after_bind();
}

void HttpServer::stop() {
  Impl& i = *impl_;
  i.ready = false;
  if (i.stop_requested.exchange(true)) return;  // httplib's stop() must run once only
  if (i.config.stop_grace.count() > 0 && i.listen_active && !i.listen_done) {
    std::this_thread::sleep_for(i.config.stop_grace);
  }
  // listen_after_bind sets listen_active before it checks stop_requested, and stop() sets
  // stop_requested before it checks listen_active: either listen returns at once, or this loop
  // sees it and waits until httplib's accept loop is running, which svr.stop() can end.
  while (i.listen_active && !i.listen_done && !i.svr.is_running()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  i.svr.stop();
}

bool HttpServer::drain_and_stop(std::chrono::milliseconds grace) {
  impl_->ready = false;
  impl_->jobs->drain();
  const auto end = std::chrono::steady_clock::now() + grace;
  bool drained = false;
  for (;;) {
    const RenderLoad load = impl_->runner.load();
    drained = load.active == 0 && load.waiting == 0 && impl_->jobs->active() == 0;
    if (drained || std::chrono::steady_clock::now() >= end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  stop();
  return drained;
}

bool HttpServer::wait_until_ready(std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!impl_->svr.is_running()) {
    if (impl_->listen_done || std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

bool HttpServer::is_running() const {
  return impl_->svr.is_running();
}
int HttpServer::port() const {
  return impl_->port;
}
void HttpServer::set_ready(bool ready) {
  impl_->ready = ready;
}
bool HttpServer::ready() const {
  return impl_->ready;
}
HttpServer::RenderLoad HttpServer::render_load() const {
  return impl_->runner.load();
}
ResultCacheStats HttpServer::result_cache_stats() const {
  return impl_->result_cache.stats();
}
const HttpConfig& HttpServer::config() const {
  return impl_->config;
}

}  // namespace swatchd::server
