#include "server/http_server.hpp"

#include <arpa/inet.h>
#include <httplib.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <deque>
#include <exception>
#include <functional>
#include <optional>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "server/multipart.hpp"
#include "server/problem.hpp"
#include "server/static_page.hpp"

namespace swatchd::server {

// ---- RenderGate -----------------------------------------------------------------------------

RenderGate::RenderGate(int max_active, int max_waiting, std::chrono::milliseconds max_wait)
    : max_active_(std::max(1, max_active)),
      max_waiting_(std::max(0, max_waiting)),
      max_wait_(max_wait) {}

RenderGate::Ticket& RenderGate::Ticket::operator=(Ticket&& o) noexcept {
  if (this != &o) {
    release();
    gate_ = o.gate_;
    o.gate_ = nullptr;
  }
  return *this;
}

void RenderGate::Ticket::release() {
  if (gate_ != nullptr) {
    gate_->release_slot();
    gate_ = nullptr;
  }
}

RenderGate::Ticket RenderGate::acquire() {
  std::unique_lock lock(mutex_);
  if (active_ < max_active_ && waiting_ == 0) {
    ++active_;
    return Ticket(this);
  }
  if (waiting_ >= max_waiting_) return Ticket();
  ++waiting_;
  const bool got = cv_.wait_for(lock, max_wait_, [&] { return active_ < max_active_; });
  --waiting_;
  if (!got) return Ticket();
  ++active_;
  return Ticket(this);
}

void RenderGate::release_slot() {
  {
    std::lock_guard lock(mutex_);
    --active_;
  }
  cv_.notify_one();
}

int RenderGate::active() const {
  std::lock_guard lock(mutex_);
  return active_;
}

int RenderGate::waiting() const {
  std::lock_guard lock(mutex_);
  return waiting_;
}

// ---- query string ---------------------------------------------------------------------------

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// Form-style decoding: "%XX" -> byte, '+' -> ' '. nullopt on a broken escape.
std::optional<std::string> decode_component(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == '+') {
      out.push_back(' ');
    } else if (c == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      int hi = hex_value(s[i + 1]), lo = hex_value(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      out.push_back(static_cast<char>(hi * 16 + lo));
      i += 2;
    } else {
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

api::Expected<api::Params> parse_query(std::string_view target) {
  api::Params params;
  auto q = target.find('?');
  if (q == std::string_view::npos) return params;
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    auto amp = query.find('&');
    std::string_view pair = query.substr(0, amp);
    query = amp == std::string_view::npos ? std::string_view() : query.substr(amp + 1);
    if (pair.empty()) continue;
    auto eq = pair.find('=');
    std::string_view raw_name = pair.substr(0, eq);
    std::string_view raw_value =
        eq == std::string_view::npos ? std::string_view() : pair.substr(eq + 1);
    auto name = decode_component(raw_name);
    if (!name) {
      return api::make_error(api::ErrorCode::MalformedOption,
                             "a query parameter name holds a broken percent escape "
                             "(% must be followed by two hex digits)");
    }
    auto value = decode_component(raw_value);
    if (!value) {
      return api::make_error(api::ErrorCode::MalformedOption,
                             "query parameter \"" + *name +
                                 "\" holds a broken percent escape (% must be followed by two "
                                 "hex digits)",
                             *name);
    }
    params.emplace_back(std::move(*name), std::move(*value));
  }
  return params;
}

// ---- worker pool ----------------------------------------------------------------------------

namespace {

// httplib's own pool queues accepted connections without bound; this one holds at most
// `max_pending` and makes the accept loop wait beyond that (the kernel backlog takes over). A
// job can never be dropped: it owns an accepted socket that only the job closes.
class BoundedPool final : public httplib::TaskQueue {
 public:
  BoundedPool(std::size_t threads, std::size_t max_pending) : max_pending_(max_pending) {
    threads_.reserve(threads);
    for (std::size_t i = 0; i < threads; ++i) threads_.emplace_back([this] { work(); });
  }
  ~BoundedPool() override { shutdown(); }

  void enqueue(std::function<void()> fn) override {
    std::unique_lock lock(mutex_);
    space_.wait(lock, [&] { return jobs_.size() < max_pending_ || shutdown_; });
    jobs_.push_back(std::move(fn));
    lock.unlock();
    work_.notify_one();
  }

  void shutdown() override {
    {
      std::lock_guard lock(mutex_);
      if (shutdown_ && threads_.empty()) return;
      shutdown_ = true;
    }
    work_.notify_all();
    space_.notify_all();
    for (auto& t : threads_) t.join();  // workers drain the queue first
    threads_.clear();
  }

 private:
  void work() {
    for (;;) {
      std::function<void()> fn;
      {
        std::unique_lock lock(mutex_);
        work_.wait(lock, [&] { return shutdown_ || !jobs_.empty(); });
        if (jobs_.empty()) return;  // shutdown_ and nothing left
        fn = std::move(jobs_.front());
        jobs_.pop_front();
      }
      space_.notify_one();
      fn();
    }
  }

  const std::size_t max_pending_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::mutex mutex_;
  std::condition_variable work_, space_;
  bool shutdown_ = false;
};

// ---- one request per connection ---------------------------------------------------------------

using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

int poll_ms(Millis budget) {
  return static_cast<int>(std::clamp<Millis::rep>(budget.count(), 0, 1000 * 3600));
}

bool wait_for(int fd, short events, Millis budget) {
  if (budget.count() <= 0) return false;
  pollfd p{fd, events, 0};
  for (;;) {
    const int r = ::poll(&p, 1, poll_ms(budget));
    if (r < 0 && errno == EINTR) continue;
    return r > 0;
  }
}

std::pair<std::string, int> socket_address(int fd, bool peer) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  const int r = peer ? ::getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len)
                     : ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  if (r != 0) return {"", -1};
  char text[INET6_ADDRSTRLEN] = {0};
  if (addr.ss_family == AF_INET) {
    const auto* a = reinterpret_cast<const sockaddr_in*>(&addr);
    ::inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
    return {text, ntohs(a->sin_port)};
  }
  if (addr.ss_family == AF_INET6) {
    const auto* a = reinterpret_cast<const sockaddr_in6*>(&addr);
    ::inet_ntop(AF_INET6, &a->sin6_addr, text, sizeof text);
    return {text, ntohs(a->sin6_port)};
  }
  return {"", -1};
}

// httplib's SocketStream bounds each recv (read timeout) but not the request: a client sending
// a byte every few seconds holds a worker forever (threat T9). This stream also has a deadline
// for everything read on the connection (request line, headers and body).
class DeadlineStream final : public httplib::Stream {
 public:
  DeadlineStream(int fd, Millis read_timeout, Millis write_timeout, Clock::time_point deadline)
      : fd_(fd), read_timeout_(read_timeout), write_timeout_(write_timeout), deadline_(deadline) {}

  bool is_readable() const override { return pos_ < end_ || wait_for(fd_, POLLIN, read_budget()); }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, write_timeout_); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (size == 0) return 0;
    if (pos_ == end_) {
      if (!wait_for(fd_, POLLIN, read_budget())) return -1;
      // Large reads (bodies) go straight to the caller; small ones (httplib reads the request
      // line and headers a byte at a time) are served from the buffer.
      if (size >= sizeof buffer_) return recv_some(ptr, size);
      const ssize_t n = recv_some(buffer_, sizeof buffer_);
      if (n <= 0) return n;
      pos_ = 0;
      end_ = static_cast<std::size_t>(n);
    }
    const std::size_t k = std::min(size, end_ - pos_);
    std::memcpy(ptr, buffer_ + pos_, k);
    pos_ += k;
    return static_cast<ssize_t>(k);
  }

  ssize_t write(const char* ptr, std::size_t size) override {
    std::size_t done = 0;
    while (done < size) {
      if (!wait_for(fd_, POLLOUT, write_timeout_)) return -1;
      const ssize_t n = ::send(fd_, ptr + done, size - done, MSG_NOSIGNAL);
      if (n < 0) {
        if (errno == EINTR || errno == EAGAIN || errno == EWOULDBLOCK) continue;
        return -1;
      }
      done += static_cast<std::size_t>(n);
    }
    return static_cast<ssize_t>(done);
  }

  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    std::tie(ip, port) = socket_address(fd_, true);
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    std::tie(ip, port) = socket_address(fd_, false);
  }
  socket_t socket() const override { return fd_; }

 private:
  Millis read_budget() const {
    const auto left = std::chrono::duration_cast<Millis>(deadline_ - Clock::now());
    return std::min(read_timeout_, left);
  }
  ssize_t recv_some(char* ptr, std::size_t size) {
    for (;;) {
      const ssize_t n = ::recv(fd_, ptr, size, 0);
      if (n < 0 && errno == EINTR) continue;
      return n;
    }
  }

  const int fd_;
  const Millis read_timeout_, write_timeout_;
  const Clock::time_point deadline_;
  char buffer_[4096];
  std::size_t pos_ = 0, end_ = 0;
};

// httplib::Server whose connections carry exactly one request, read under a deadline, and end
// with a lingering close: the answer is followed by FIN, then what the client still sends (the
// body a guard refused to read) is drained for a moment, so that closing with unread bytes
// does not send a RST that can destroy the answer before the client reads it (RFC 9112 9.6).
class OneShotServer final : public httplib::Server {
 public:
  explicit OneShotServer(const HttpConfig& config) : config_(config) {}

 private:
  bool process_and_close_socket(socket_t sock) override {
    bool ok = false;
    try {
      DeadlineStream stream(sock, config_.read_timeout, config_.write_timeout,
                            Clock::now() + config_.request_read_deadline);
      bool connection_closed = false;
      // Ranges are never served (the guards refuse them); dropping them here keeps httplib from
      // slicing or multiplying any body it writes (threat T10).
      ok = process_request(stream, /*close_connection=*/true, connection_closed,
                           [](httplib::Request& req) { req.ranges.clear(); });
    } catch (...) {
      ok = false;  // never let an exception end the worker thread
    }
    linger_and_close(sock);
    return ok;
  }

  void linger_and_close(int fd) const {
    ::shutdown(fd, SHUT_WR);
    const auto until = Clock::now() + config_.linger_timeout;
    std::size_t drained = 0;
    char sink[16384];
    while (drained < kMaxLingerBytes) {
      if (!wait_for(fd, POLLIN, std::chrono::duration_cast<Millis>(until - Clock::now()))) break;
      const ssize_t n = ::recv(fd, sink, sizeof sink, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      drained += static_cast<std::size_t>(n);
    }
    ::close(fd);
  }

  static constexpr std::size_t kMaxLingerBytes = 8u << 20;
  const HttpConfig& config_;
};

using httplib::Request;
using httplib::Response;
using HandlerResponse = httplib::Server::HandlerResponse;

constexpr const char* kSwatchesPath = "/v1/swatches";

struct Route {
  const char* path;
  const char* allow;  // the Allow header of a 405
  bool post;
};
constexpr Route kRoutes[] = {
    {"/v1/swatches", "POST", true},
    {"/healthz", "GET, HEAD", false},
    {"/readyz", "GET, HEAD", false},
    {"/v1/info", "GET, HEAD", false},
    // The upload page: server/static_page.hpp serves these, server/static holds them.
    {"/", "GET, HEAD", false},
    {"/app.js", "GET, HEAD", false},
    {"/favicon.png", "GET, HEAD", false},
    {"/files.js", "GET, HEAD", false},
    {"/style.css", "GET, HEAD", false},
};

// httplib parses Range before any handler runs and applies it to whatever body is written,
// error bodies included (threat T10: multi-range amplification). Every Range request is refused,
// and its parsed ranges are dropped so that the refusal itself is not sliced or multiplied.
// `req` is httplib's non-const local Request (process_request), handed to handlers as const&;
// modifying it through const_cast is well defined.
void drop_ranges(const Request& req) {
  const_cast<Request&>(req).ranges.clear();
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return std::string(s);
}

std::string json_text(const nlohmann::json& j) {
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

// ---- HttpServer -----------------------------------------------------------------------------

struct HttpServer::Impl {
  Impl(SwatchService& s, HttpConfig c)
      : service(s),
        config(std::move(c)),
        gate(config.max_concurrent_renders, config.max_queued, config.max_queue_wait) {}

  SwatchService& service;
  HttpConfig config;
  OneShotServer svr{config};
  RenderGate gate;
  std::atomic<bool> ready{true};
  std::atomic<bool> stop_requested{false}, listen_active{false}, listen_done{false};
  std::atomic<int> port{-1};

  std::size_t body_limit() const { return service.config().limits.max_body_bytes; }

  void send_problem(Response& res, const Problem& p) const {
    res.status = p.status;
    res.body = problem_body(p);
    res.set_header("Content-Type", kProblemContentType);
    res.set_header("Cache-Control", "no-store");
    if (p.status == 503) {
      res.set_header("Retry-After", std::to_string(std::max(0, config.retry_after_seconds)));
    }
  }
  void send_error(Response& res, const api::ApiError& e) const {
    send_problem(res, problem_from_error(e));
  }
  void send_json(Response& res, int status, const nlohmann::json& j) const {
    res.status = status;
    res.body = json_text(j);
    res.set_header("Content-Type", "application/json");
    res.set_header("Cache-Control", "no-store");
  }

  // The pre-routing guards: nullopt = let the request through.
  std::optional<Problem> guard(const Request& req) const {
    using api::ErrorCode;
    if (req.has_header("Transfer-Encoding")) {
      return problem_from_error(api::make_error(
          ErrorCode::LengthRequired,
          "Transfer-Encoding is not accepted (chunked bodies are refused): send the body with "
          "a Content-Length header"));
    }
    if (req.has_header("Content-Encoding")) {
      for (std::size_t i = 0, n = req.get_header_value_count("Content-Encoding"); i < n; ++i) {
        if (lower(trim(req.get_header_value("Content-Encoding", i))) != "identity") {
          return problem_from_error(api::make_error(
              ErrorCode::UnsupportedMediaType,
              "Content-Encoding is not accepted: send the body uncompressed (identity)"));
        }
      }
    }
    if (req.has_header("Range")) {
      return problem_from_error(api::make_error(ErrorCode::RangeNotSatisfiable,
                                                "Range requests are not served: send the "
                                                "request without a Range header"));
    }
    const Route* route = nullptr;
    for (const Route& r : kRoutes) {
      if (req.path == r.path) route = &r;
    }
    if (route == nullptr) {
      return problem_from_error(
          api::make_error(ErrorCode::NotFound,
                          "no such resource; the routes are POST /v1/swatches, GET /healthz, "
                          "GET /readyz, GET /v1/info and GET / (the upload page)"));
    }
    const bool method_ok =
        route->post ? req.method == "POST" : (req.method == "GET" || req.method == "HEAD");
    if (!method_ok) {
      Problem p = protocol_problem(405, "method_not_allowed",
                                   std::string("this resource only accepts ") + route->allow);
      return p;
    }
    if (route->post) {
      const std::size_t count = req.get_header_value_count("Content-Length");
      if (count == 0) {
        return problem_from_error(api::make_error(
            ErrorCode::LengthRequired,
            "POST needs a Content-Length header (bodies without a length are refused)"));
      }
      if (count > 1) {
        return problem_from_error(api::make_error(
            ErrorCode::MalformedUpload, "the request has more than one Content-Length header"));
      }
      const std::string value = trim(req.get_header_value("Content-Length"));
      const bool digits = !value.empty() && value.size() <= 19 &&
                          std::all_of(value.begin(), value.end(), [](char c) {
                            return std::isdigit(static_cast<unsigned char>(c)) != 0;
                          });
      if (!digits) {
        return problem_from_error(api::make_error(
            ErrorCode::MalformedUpload, "Content-Length must be a decimal number of bytes"));
      }
      const unsigned long long length = std::stoull(value);
      if (length > body_limit()) {
        return problem_from_error(api::make_error(
            ErrorCode::PayloadTooLarge, "the request body is " + std::to_string(length) +
                                            " bytes; the limit is " + std::to_string(body_limit()) +
                                            " bytes (SWATCHD_MAX_BODY_BYTES)"));
      }
    }
    return std::nullopt;
  }

  // Problems for httplib's own error statuses (bad request line, 414, a broken Range, ...).
  Problem problem_for_status(int status) const {
    using api::ErrorCode;
    switch (status) {
      case 400:
        return protocol_problem(400, "bad_request",
                                "the request line, headers or body could not be parsed");
      case 404:
        return problem_from_error(api::make_error(ErrorCode::NotFound, "no such resource"));
      case 411:
        return problem_from_error(
            api::make_error(ErrorCode::LengthRequired, "a Content-Length header is required"));
      case 413:
        return problem_from_error(
            api::make_error(ErrorCode::PayloadTooLarge, "the request body is over the limit of " +
                                                            std::to_string(body_limit()) +
                                                            " bytes (SWATCHD_MAX_BODY_BYTES)"));
      case 414:
        return protocol_problem(
            414, "uri_too_long",
            "the request target is over 8192 bytes (the HTTP library's fixed limit); "
            "long ior or material lists are refused here before their own limits apply");
      case 415:
        return problem_from_error(
            api::make_error(ErrorCode::UnsupportedMediaType, "unsupported media type"));
      case 416:
        return problem_from_error(
            api::make_error(ErrorCode::RangeNotSatisfiable, "Range requests are not served"));
      case 417:
        return protocol_problem(417, "expectation_failed", "the Expect header is not supported");
      case 503:
        return problem_from_error(api::make_error(ErrorCode::NotReady, "the service is not ready"));
      default:
        if (status >= 500) {
          return problem_from_error(
              api::make_error(ErrorCode::Internal, "the request could not be handled"));
        }
        return protocol_problem(status, "http_" + std::to_string(status),
                                "the request was refused");
    }
  }

  Problem read_failure(const Response& res) const {
    if (res.status == 413) return problem_for_status(413);
    return problem_from_error(api::make_error(
        api::ErrorCode::MalformedUpload,
        "the request body could not be read: the connection closed or timed out before "
        "Content-Length bytes arrived, or the multipart body is malformed"));
  }

  void handle_swatches(const Request& req, Response& res, const httplib::ContentReader& reader) {
    using api::ErrorCode;
    if (!ready.load()) {
      send_error(res, api::make_error(ErrorCode::NotReady,
                                      "the service is stopping; retry on another instance"));
      return;
    }
    auto params = parse_query(req.target);
    if (!params) {
      send_error(res, params.error());
      return;
    }

    SwatchRequest request;
    request.params = std::move(*params);
    const std::string type = media_type(req.get_header_value("Content-Type"));
    const std::size_t limit = body_limit();

    if (type == "model/gltf-binary" || type == "model/gltf+json") {
      request.upload.kind =
          type == "model/gltf-binary" ? api::Upload::Kind::Glb : api::Upload::Kind::GltfJson;
      std::string& body = request.upload.document;
      const auto declared = req.get_header_value<std::uint64_t>("Content-Length");
      body.reserve(static_cast<std::size_t>(std::min<std::uint64_t>(declared, limit)));
      const bool ok = reader([&](const char* data, std::size_t size) {
        if (body.size() + size > limit) return false;
        body.append(data, size);
        return true;
      });
      if (!ok) {
        send_problem(res, read_failure(res));
        return;
      }
    } else if (type == "multipart/form-data" && !req.is_multipart_form_data()) {
      // httplib only runs its multipart parser for the lower-case spelling.
      send_error(res, api::make_error(ErrorCode::UnsupportedMediaType,
                                      "write the Content-Type as \"multipart/form-data\" in lower "
                                      "case; accepted: model/gltf-binary, model/gltf+json, "
                                      "multipart/form-data"));
      return;
    } else if (type == "multipart/form-data") {
      auto boundary = multipart_boundary(req.get_header_value("Content-Type"));
      if (!boundary) {
        send_error(res, boundary.error());
        return;
      }
      MultipartCollector parts(service.config().limits);
      const bool ok = reader(
          [&](const httplib::MultipartFormData& part) {
            return parts.on_part(part.name, part.filename);
          },
          [&](const char* data, std::size_t size) { return parts.on_data(data, size); });
      if (!ok) {
        if (parts.error()) {
          send_error(res, *parts.error());
        } else {
          send_problem(res, read_failure(res));
        }
        return;
      }
      auto upload = parts.finish();
      if (!upload) {
        send_error(res, upload.error());
        return;
      }
      request.upload = std::move(upload->upload);
      request.environment_bytes = std::move(upload->environment_bytes);
    } else {
      send_error(res,
                 api::make_error(ErrorCode::UnsupportedMediaType,
                                 type.empty()
                                     ? "the request has no Content-Type header; accepted: "
                                       "model/gltf-binary, model/gltf+json, multipart/form-data"
                                     : "Content-Type is not accepted; accepted: model/gltf-binary, "
                                       "model/gltf+json, multipart/form-data"));
      return;
    }

    RenderGate::Ticket ticket = gate.acquire();
    if (!ticket) {
      send_error(res, api::make_error(ErrorCode::Busy,
                                      "the render queue is full; retry after Retry-After "
                                      "seconds"));
      return;
    }
    auto response = service.handle(request);
    ticket.release();
    if (!response) {
      send_error(res, response.error());
      return;
    }
    res.status = 200;
    for (const auto& [name, value] : response->headers) res.set_header(name, value);
    res.set_header("Server-Timing", server_timing(response->timings));
    res.set_header("Cache-Control", "no-store");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Content-Type", response->content_type);
    res.body = std::move(response->body);
  }

  void install() {
    const HttpConfig& c = config;
    auto sec = [](std::chrono::milliseconds ms) {
      return std::pair<time_t, time_t>(static_cast<time_t>(ms.count() / 1000),
                                       static_cast<time_t>((ms.count() % 1000) * 1000));
    };
    auto [rs, rus] = sec(c.read_timeout);
    auto [ws, wus] = sec(c.write_timeout);
    svr.set_read_timeout(rs, rus);
    svr.set_write_timeout(ws, wus);
    svr.set_keep_alive_max_count(1);
    svr.set_keep_alive_timeout(1);
    svr.set_payload_max_length(body_limit());

    const std::size_t threads =
        c.worker_threads > 0 ? static_cast<std::size_t>(c.worker_threads)
                             : static_cast<std::size_t>(std::max(1, c.max_concurrent_renders) +
                                                        std::max(0, c.max_queued) + 4);
    const std::size_t pending = static_cast<std::size_t>(std::max(1, c.max_pending_connections));
    svr.new_task_queue = [threads, pending] { return new BoundedPool(threads, pending); };

    svr.set_pre_routing_handler([this](const Request& req, Response& res) {
      if (auto p = guard(req)) {
        drop_ranges(req);
        send_problem(res, *p);
        if (p->status == 405) {
          for (const Route& r : kRoutes) {
            if (req.path == r.path) res.set_header("Allow", r.allow);
          }
        }
        return HandlerResponse::Handled;
      }
      return HandlerResponse::Unhandled;
    });

    // Expect: 100-continue must not invite a body the guards would refuse.
    svr.set_expect_100_continue_handler([this](const Request& req, Response& res) {
      if (auto p = guard(req)) {
        drop_ranges(req);
        send_problem(res, *p);
        return p->status;
      }
      return 100;
    });

    // Runs for every answer >= 400 (httplib's and ours) just before it is written.
    svr.set_error_handler(
        httplib::Server::HandlerWithResponse([this](const Request& req, Response& res) {
          drop_ranges(req);
          if (res.get_header_value("Content-Type") == kProblemContentType) {
            return HandlerResponse::Handled;
          }
          try {
            const int status = res.status;
            res.headers.clear();
            send_problem(res, problem_for_status(status));
          } catch (...) {
            res.headers.clear();
            res.status = 500;
            res.body = R"({"type":"about:blank","title":"Internal Server Error","status":500,)"
                       R"("code":"internal","detail":"the request could not be handled"})";
            res.set_header("Content-Type", kProblemContentType);
          }
          return HandlerResponse::Handled;
        }));

    // Replaces httplib's default, which copies e.what() into an EXCEPTION_WHAT header.
    svr.set_exception_handler([this](const Request&, Response& res, std::exception_ptr ep) {
      std::string what = "unknown exception";
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      for (char& ch : what) {
        if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = ' ';
      }
      std::fprintf(stderr, "swatchd: unhandled exception in a request handler: %s\n", what.c_str());
      res.headers.clear();
      res.body.clear();
      send_error(res, api::make_error(api::ErrorCode::Internal,
                                      "an unexpected error occurred while handling the request"));
    });

    svr.Post(kSwatchesPath,
             [this](const Request& req, Response& res, const httplib::ContentReader& reader) {
               handle_swatches(req, res, reader);
             });
    svr.Get("/healthz", [this](const Request&, Response& res) {
      send_json(res, 200, {{"status", "ok"}});
    });
    svr.Get("/readyz", [this](const Request&, Response& res) {
      if (ready.load()) {
        send_json(res, 200, {{"status", "ready"}});
      } else {
        send_error(res, api::make_error(api::ErrorCode::NotReady, "the service is stopping"));
      }
    });
    svr.Get("/v1/info",
            [this](const Request&, Response& res) { send_json(res, 200, service.info()); });
    add_static_routes(svr);
  }
};

HttpServer::HttpServer(SwatchService& service, HttpConfig config)
    : impl_(std::make_unique<Impl>(service, std::move(config))) {
  impl_->install();
}

HttpServer::~HttpServer() {
  stop();
}

bool HttpServer::bind_to_port(const std::string& host, int port) {
  if (port == 0) {
    const int bound = impl_->svr.bind_to_any_port(host);
    if (bound <= 0) return false;
    impl_->port = bound;
    return true;
  }
  if (!impl_->svr.bind_to_port(host, port)) return false;
  impl_->port = port;
  return true;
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
  return RenderLoad{impl_->gate.active(), impl_->gate.waiting()};
}
const HttpConfig& HttpServer::config() const {
  return impl_->config;
}
const std::string& HttpServer::config_host() const {
  return impl_->config.host;
}
int HttpServer::config_port() const {
  return impl_->config.port;
}

}  // namespace swatchd::server
