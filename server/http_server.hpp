// The HTTP front door: cpp-httplib 0.11.4 (Debian's .so) around SwatchService. This file owns the
// configuration and the lifecycle (bind, listen, ready, stop); what it is made of:
//   server/connection   one request per connection, read deadline, lingering close, worker pool
//   server/guards       what is refused before routing (411, 415, 416, 404, 405, 413, ...)
//   server/routes       the routes and their handlers (server/job_routes: /v1/jobs)
//   server/render_gate  admission of renders (behind server/render_runner.hpp)
//   server/observer     request ids, the access log and the metrics (GET /metrics)
// Every non-2xx answer is application/problem+json (server/problem.hpp).
#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "server/access_log.hpp"
#include "server/auth.hpp"
#include "server/memory_job_store.hpp"
#include "server/render_runner.hpp"
#include "server/result_cache.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::server {

struct HttpConfig {
  std::string host = "127.0.0.1";
  int port = 8080;                                // 0 = an ephemeral port (see port())
  std::chrono::milliseconds read_timeout{5000};   // per recv (httplib has no per-request one)
  std::chrono::milliseconds write_timeout{5000};  // per send
  std::chrono::milliseconds request_read_deadline{60000};  // all of request line, headers and
                                                           // body must arrive within this
  std::chrono::milliseconds linger_timeout{1000};   // after the answer: drain what the client
                                                    // still sends, at most this long
  int max_concurrent_renders = 1;                   // one device: renders run one at a time
  int max_queued = 8;                               // renders waiting for a slot; more -> 503
  std::chrono::milliseconds max_queue_wait{30000};  // a queued render gives up (503) after this
  int retry_after_seconds = 1;                      // Retry-After of 503 busy / not_ready
  int worker_threads = 0;                           // 0 = max_concurrent + max_queued + 4
  int max_pending_connections = 64;                 // accepted, waiting for a worker; past it
                                                    // the accept loop waits (kernel backlog)
  std::chrono::milliseconds stop_grace{0};          // stop(): time /readyz answers 503 before
                                                    // the listener closes
  // The job store of /v1/jobs (server/memory_job_store.hpp); threads 0 = max_concurrent_renders.
  MemoryJobStoreConfig jobs{.threads = 0};
  // redis://host[:port][/db]: the jobs live in Redis, shared by every replica that names it
  // (server/redis_job_store.hpp); empty: in this process's memory.
  std::string redis_url;
  // Bearer tokens (server/auth.hpp); nullptr: none. Not owned; outlives the server.
  const Auth* auth = nullptr;
  bool access_log = true;           // one JSON line per request
  AccessLog::Sink access_log_sink;  // where the lines go; empty: stderr
};

class HttpServer {
 public:
  // Renders through a RenderGate (max_concurrent_renders, max_queued) in front of service.
  HttpServer(SwatchService& service, HttpConfig config = {});
  // Renders through `runner` (serve: the scheduler and worker pool), which outlives the server.
  HttpServer(SwatchService& service, HttpConfig config, RenderRunner& runner);
  ~HttpServer();  // the thread running listen() must have been joined
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // bind_to_port + listen_after_bind. Blocks until stop(); false if binding or serving failed.
  bool listen() { return listen(config().host, config().port); }
  bool listen(const std::string& host, int port);
  // Port 0 picks an ephemeral port; port() returns the one bound.
  bool bind_to_port(const std::string& host, int port);
  bool listen_after_bind();  // blocks until stop()

  // /readyz off (and new renders 503 not_ready), wait stop_grace, close the listener. In-flight
  // requests finish; listen() returns once they have. Safe from any thread, any time, repeatedly.
  void stop();
  // Graceful shutdown: /readyz off and new renders and jobs 503 at once; waits until no render
  // runs or waits and no job is queued or running (or `grace` passed), then stop(). True when
  // every render and job finished within the grace.
  bool drain_and_stop(std::chrono::milliseconds grace);

  // True once the accept loop runs (tests: start listen() in a thread, then wait here).
  bool wait_until_ready(std::chrono::milliseconds timeout = std::chrono::seconds(5)) const;
  bool is_running() const;
  int port() const;

  void set_ready(bool ready);
  bool ready() const;

  using RenderLoad = server::RenderLoad;
  RenderLoad render_load() const;               // renders running / queued right now
  ResultCacheStats result_cache_stats() const;  // hits, misses, bytes (for /metrics)

  const HttpConfig& config() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swatchd::server
