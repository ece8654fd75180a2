#include "server/connection.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <tuple>
#include <utility>
#include <vector>

#include "server/problem.hpp"
#include "server/request_id.hpp"

namespace swatchd::server {
namespace {

using Clock = std::chrono::steady_clock;
using Millis = std::chrono::milliseconds;

// httplib's own pool queues accepted connections without bound; this one holds at most
// `max_pending` and makes the accept loop wait beyond that (the kernel backlog takes over). A
// job can never be dropped: it owns an accepted socket that only the job closes.
class BoundedPool final : public httplib::TaskQueue {
 public:
  // `before_shutdown` runs first in shutdown(), while the workers still take jobs.
  BoundedPool(std::size_t threads, std::size_t max_pending, std::function<void()> before_shutdown)
      : max_pending_(max_pending), before_shutdown_(std::move(before_shutdown)) {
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
    if (before_shutdown_) std::exchange(before_shutdown_, nullptr)();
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
  std::function<void()> before_shutdown_;
  std::vector<std::thread> threads_;
  std::deque<std::function<void()>> jobs_;
  std::mutex mutex_;
  std::condition_variable work_, space_;
  bool shutdown_ = false;
};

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
// for everything read on the connection (request line, headers and body). It starts with the
// bytes the header gate already read (`head`).
class DeadlineStream final : public httplib::Stream {
 public:
  DeadlineStream(int fd, Millis read_timeout, Millis write_timeout, Clock::time_point deadline,
                 std::string head)
      : fd_(fd),
        read_timeout_(read_timeout),
        write_timeout_(write_timeout),
        deadline_(deadline),
        head_(std::move(head)),
        bytes_in_(head_.size()) {}

  bool is_readable() const override {
    return head_pos_ < head_.size() || pos_ < end_ || wait_for(fd_, POLLIN, read_budget());
  }
  bool is_writable() const override { return wait_for(fd_, POLLOUT, write_timeout_); }

  ssize_t read(char* ptr, std::size_t size) override {
    if (size == 0) return 0;
    if (head_pos_ < head_.size()) {
      const std::size_t k = std::min(size, head_.size() - head_pos_);
      std::memcpy(ptr, head_.data() + head_pos_, k);
      head_pos_ += k;
      return static_cast<ssize_t>(k);
    }
    if (pos_ == end_) {
      if (!wait_for(fd_, POLLIN, read_budget())) return -1;
      // Large reads (bodies) go straight to the caller; small ones (httplib reads the request
      // line and headers a byte at a time) are served from the buffer.
      if (size >= sizeof buffer_) return count_in(recv_some(ptr, size));
      const ssize_t n = count_in(recv_some(buffer_, sizeof buffer_));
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
      bytes_out_ += static_cast<std::size_t>(n);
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

  std::size_t bytes_in() const { return bytes_in_; }
  std::size_t bytes_out() const { return bytes_out_; }

 private:
  ssize_t count_in(ssize_t n) {
    if (n > 0) bytes_in_ += static_cast<std::size_t>(n);
    return n;
  }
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
  const std::string head_;
  std::size_t head_pos_ = 0;
  char buffer_[4096];
  std::size_t pos_ = 0, end_ = 0;
  std::size_t bytes_in_ = 0, bytes_out_ = 0;
};

std::pair<time_t, time_t> seconds_and_micros(Millis ms) {
  return {static_cast<time_t>(ms.count() / 1000), static_cast<time_t>((ms.count() % 1000) * 1000)};
}

constexpr std::size_t kMaxLingerBytes = 8u << 20;

// What a just-accepted connection has already sent, without waiting.
std::string read_waiting_bytes(int fd, std::size_t max) {
  std::string head(max, '\0');
  ssize_t n;
  do {
    n = ::recv(fd, head.data(), max, MSG_DONTWAIT);
  } while (n < 0 && errno == EINTR);
  head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  return head;
}

// 431 for a request line and headers longer than the gate holds: httplib checks each header
// line, not their sum. Written here, before httplib has parsed anything, with a request id like
// every other answer.
void answer_overlong_head(int fd, std::size_t max_head, Millis write_timeout) {
  const std::string id = new_request_id();
  nlohmann::json body =
      to_json(protocol_problem(431, "header_too_large",
                               "the request line and headers take more than " +
                                   std::to_string(max_head) + " bytes; that is the limit"));
  body["request_id"] = id;
  const std::string text = body.dump();
  const std::string answer = "HTTP/1.1 431 " + std::string(reason_phrase(431)) +
                             "\r\nContent-Type: " + kProblemContentType +
                             "\r\nContent-Length: " + std::to_string(text.size()) + "\r\n" +
                             kRequestIdHeader + ": " + id + "\r\nConnection: close\r\n\r\n" + text;
  std::size_t done = 0;
  while (done < answer.size() && wait_for(fd, POLLOUT, write_timeout)) {
    const ssize_t n = ::send(fd, answer.data() + done, answer.size() - done, MSG_NOSIGNAL);
    if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
}

HeaderGate::Config gate_config(const ConnectionConfig& c) {
  HeaderGate::Config g;
  g.idle_timeout = c.read_timeout;
  g.deadline = c.request_read_deadline;
  g.max_parked = c.max_parked_connections;
  g.max_head_bytes = c.max_head_bytes;
  return g;
}

}  // namespace

OneShotServer::OneShotServer(const ConnectionConfig& config)
    : config_(config),
      gate_(gate_config(config), [this](int fd, Clock::time_point accepted, std::string head) {
        pool_->enqueue([this, fd, accepted, head = std::move(head)]() mutable {
          serve(fd, accepted, std::move(head));
        });
      }) {
  const auto [rs, rus] = seconds_and_micros(config_.read_timeout);
  const auto [ws, wus] = seconds_and_micros(config_.write_timeout);
  set_read_timeout(rs, rus);
  set_write_timeout(ws, wus);
  set_keep_alive_max_count(1);
  set_keep_alive_timeout(1);
  const std::size_t threads = std::max<std::size_t>(1, config_.worker_threads);
  const std::size_t pending = std::max<std::size_t>(1, config_.max_pending_connections);
  // SO_REUSEADDR (a restart may bind at once), not httplib's default SO_REUSEPORT, which would
  // let a second server bind the same port and take half its connections.
  set_socket_options([this](socket_t s) {
    int yes = 1;
    ::setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    listen_socket_ = s;
  });
  new_task_queue = [this, threads, pending] {
    // httplib shuts its queue down once the accept loop has ended: the gate goes first, so
    // nothing it holds is handed to a pool that no longer takes jobs.
    auto* pool = new BoundedPool(threads, pending, [this] { gate_.stop(); });
    pool_ = pool;
    return pool;
  };
}

bool OneShotServer::raise_backlog() const {
  return listen_socket_ >= 0 && ::listen(listen_socket_, std::max(1, config_.listen_backlog)) == 0;
}

// A connection whose request head has arrived is served now; one still sending it waits in the
// gate, off this worker thread, and comes back through the pool when it is complete.
bool OneShotServer::process_and_close_socket(socket_t sock) {
  const auto accepted = Clock::now();
  const std::size_t max_head = config_.max_head_bytes;
  std::string head = read_waiting_bytes(sock, max_head);
  if (!HeaderGate::head_complete(head) && head.size() < max_head &&
      gate_.park(sock, accepted, std::move(head)))
    return true;
  return serve(sock, accepted, std::move(head));
}

bool OneShotServer::serve(int sock, Clock::time_point accepted, std::string head) {
  const std::size_t max_head = config_.max_head_bytes;
  // A request line longer than that is httplib's to refuse (414 uri_too_long).
  if (head.size() >= max_head && !HeaderGate::head_complete(head) &&
      head.find('\n') != std::string::npos) {
    answer_overlong_head(sock, max_head, config_.write_timeout);
    linger_and_close(sock);
    return false;
  }
  bool ok = false;
  bool observed = false;  // begun and not ended yet
  try {
    DeadlineStream stream(sock, config_.read_timeout, config_.write_timeout,
                          accepted + config_.request_read_deadline, std::move(head));
    bool connection_closed = false;
    if (config_.observer != nullptr) {
      config_.observer->begin();
      observed = true;
    }
    // Ranges are never served (the guards refuse them); dropping them here keeps httplib from
    // slicing or multiplying any body it writes (threat T10).
    ok = process_request(stream, /*close_connection=*/true, connection_closed,
                         [](httplib::Request& req) { req.ranges.clear(); });
    if (observed) {
      observed = false;
      config_.observer->end(stream.bytes_in(), stream.bytes_out());
    }
  } catch (...) {
    ok = false;  // never let an exception end the worker thread
  }
  if (observed) config_.observer->abandon();  // an exception cut the request short
  linger_and_close(sock);
  return ok;
}

void OneShotServer::linger_and_close(int fd) const {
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

}  // namespace swatchd::server
