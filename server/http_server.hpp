// The HTTP front door: cpp-httplib 0.11.4 (Debian's .so) around SwatchService::handle.
//
// Routes
//   POST /v1/swatches   body: model/gltf-binary (GLB), model/gltf+json (.gltf) or
//                       multipart/form-data (see server/multipart.hpp); query -> api::Params
//   GET  /healthz       200 {"status":"ok"} while the process serves requests
//   GET  /readyz        200 {"status":"ready"}, or 503 not_ready once set_ready(false) / stop()
//   GET  /v1/info       SwatchService::info()
// Unknown path -> 404, known path with another method -> 405 (+ Allow); every non-2xx answer is
// application/problem+json (server/problem.hpp).
//
// Guards (threats T8-T12 of shared/research/reliability.md), run in httplib's pre-routing
// handler, i.e. before any body byte is read:
//   Transfer-Encoding (any)                  411 length_required
//   Content-Encoding other than identity     415 unsupported_media_type
//   Range (any)                              416 range_not_satisfiable
//   POST without Content-Length              411 length_required
//   repeated / non-numeric Content-Length    400 malformed_upload
//   Content-Length > limits.max_body_bytes   413 payload_too_large (limit named in detail)
// plus: exactly one request per connection (an unread body can never be taken for the next
// request), a per-recv read timeout and a whole-request read deadline (slow senders), a lingering
// close (a refused body does not turn the answer into a RST), a bounded worker pool, no exception
// text in headers, and nothing from the request is ever copied into a response header.
//
// Renders are admitted by a RenderGate: at most max_concurrent_renders run, at most max_queued
// wait (each at most max_queue_wait); anything past that is answered 503 busy + Retry-After.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>

#include "api/error.hpp"
#include "api/options.hpp"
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
};

// Counting semaphore with a bounded wait queue.
class RenderGate {
 public:
  RenderGate(int max_active, int max_waiting, std::chrono::milliseconds max_wait);

  class Ticket {
   public:
    Ticket() = default;
    explicit Ticket(RenderGate* gate) : gate_(gate) {}
    Ticket(Ticket&& o) noexcept : gate_(o.gate_) { o.gate_ = nullptr; }
    Ticket& operator=(Ticket&& o) noexcept;
    Ticket(const Ticket&) = delete;
    Ticket& operator=(const Ticket&) = delete;
    ~Ticket() { release(); }
    explicit operator bool() const { return gate_ != nullptr; }
    void release();

   private:
    RenderGate* gate_ = nullptr;
  };

  // A held slot, or an empty ticket when the queue is full or the wait timed out.
  Ticket acquire();
  int active() const;
  int waiting() const;

 private:
  void release_slot();

  const int max_active_, max_waiting_;
  const std::chrono::milliseconds max_wait_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  int active_ = 0, waiting_ = 0;
};

// The query string of a request target ("/v1/swatches?ior=1.5&ior=2") as api::Params: every
// parameter in order, repeated names kept, percent-decoding and '+' as space applied. A broken
// percent escape is a malformed_option naming the parameter.
api::Expected<api::Params> parse_query(std::string_view target);

class HttpServer {
 public:
  HttpServer(SwatchService& service, HttpConfig config = {});
  ~HttpServer();  // the thread running listen() must have been joined
  HttpServer(const HttpServer&) = delete;
  HttpServer& operator=(const HttpServer&) = delete;

  // bind_to_port + listen_after_bind. Blocks until stop(); false if binding or serving failed.
  bool listen() { return listen(config_host(), config_port()); }
  bool listen(const std::string& host, int port);
  // Port 0 picks an ephemeral port; port() returns the one bound.
  bool bind_to_port(const std::string& host, int port);
  bool listen_after_bind();  // blocks until stop()

  // /readyz off (and new renders 503 not_ready), wait stop_grace, close the listener. In-flight
  // requests finish; listen() returns once they have. Safe from any thread, any time, repeatedly.
  void stop();

  // True once the accept loop runs (tests: start listen() in a thread, then wait here).
  bool wait_until_ready(std::chrono::milliseconds timeout = std::chrono::seconds(5)) const;
  bool is_running() const;
  int port() const;

  void set_ready(bool ready);
  bool ready() const;

  struct RenderLoad {
    int active = 0, waiting = 0;
  };
  RenderLoad render_load() const;  // renders running / queued right now

  const HttpConfig& config() const;

 private:
  const std::string& config_host() const;
  int config_port() const;

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace swatchd::server
