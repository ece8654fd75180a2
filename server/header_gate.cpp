#include "server/header_gate.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <tuple>
#include <utility>
#include <vector>

namespace swatchd::server {

HeaderGate::HeaderGate(const Config& config, Ready ready)
    : config_(config), ready_(std::move(ready)) {
  wake_fd_ = ::eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
  if (wake_fd_ < 0) {
    stopping_ = true;  // no gate: park() refuses, connections are served as they come
    return;
  }
  thread_ = std::thread([this] { run(); });
}

HeaderGate::~HeaderGate() {
  stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

bool HeaderGate::head_complete(const std::string& bytes) {
  return bytes.find("\r\n\r\n") != std::string::npos || bytes.find("\n\n") != std::string::npos;
}

bool HeaderGate::park(int fd, Clock::time_point accepted, std::string&& head) {
  {
    std::lock_guard lock(mutex_);
    if (stopping_) return false;
    if (parked_.size() >= std::max<std::size_t>(1, config_.max_parked)) {
      auto oldest = std::min_element(parked_.begin(), parked_.end(), [](auto& a, auto& b) {
        return a.second.accepted < b.second.accepted;
      });
      ::close(oldest->first);
      parked_.erase(oldest);
    }
    parked_[fd] = Parked{accepted, Clock::now(), std::move(head)};
  }
  wake();
  return true;
}

void HeaderGate::stop() {
  {
    std::lock_guard lock(mutex_);
    if (stopping_ && !thread_.joinable()) return;
    stopping_ = true;
  }
  wake();
  if (thread_.joinable()) thread_.join();
  std::lock_guard lock(mutex_);
  for (const auto& [fd, p] : parked_) ::close(fd);
  parked_.clear();
}

std::size_t HeaderGate::parked() const {
  std::lock_guard lock(mutex_);
  return parked_.size();
}

void HeaderGate::wake() {
  if (wake_fd_ < 0) return;
  const std::uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

HeaderGate::Clock::time_point HeaderGate::expiry(const Parked& p) const {
  return std::min(p.last_byte + config_.idle_timeout, p.accepted + config_.deadline);
}

bool HeaderGate::read_some(int fd, Parked& p) {
  char buffer[4096];
  for (;;) {
    const std::size_t room =
        config_.max_head_bytes - std::min(config_.max_head_bytes, p.head.size());
    const ssize_t n = ::recv(fd, buffer, std::min(room, sizeof buffer), MSG_DONTWAIT);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) return false;
    if (n <= 0) return true;  // closed or failed before its head was complete
    p.last_byte = Clock::now();
    const std::size_t from = p.head.size() >= 3 ? p.head.size() - 3 : 0;
    p.head.append(buffer, static_cast<std::size_t>(n));
    if (head_complete(p.head.substr(from)) || p.head.size() >= config_.max_head_bytes) return true;
  }
}

void HeaderGate::run() {
  std::vector<pollfd> fds;
  std::vector<std::tuple<int, Clock::time_point, std::string>> ready;
  for (;;) {
    fds.assign(1, pollfd{wake_fd_, POLLIN, 0});
    Clock::time_point next = Clock::time_point::max();
    {
      std::lock_guard lock(mutex_);
      if (stopping_) return;
      const auto now = Clock::now();
      for (auto it = parked_.begin(); it != parked_.end();) {
        const auto until = expiry(it->second);
        if (until <= now) {
          ::close(it->first);  // quiet too long, or too slow: no request to answer
          it = parked_.erase(it);
          continue;
        }
        next = std::min(next, until);
        fds.push_back(pollfd{it->first, POLLIN, 0});
        ++it;
      }
    }
    int timeout_ms = -1;
    if (next != Clock::time_point::max()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now());
      timeout_ms = static_cast<int>(std::clamp<std::int64_t>(left.count() + 1, 0, 3600 * 1000));
    }
    if (::poll(fds.data(), fds.size(), timeout_ms) < 0 && errno != EINTR) continue;
    if (fds[0].revents != 0) {
      std::uint64_t count = 0;
      [[maybe_unused]] const ssize_t n = ::read(wake_fd_, &count, sizeof count);
    }
    {
      std::lock_guard lock(mutex_);
      for (std::size_t i = 1; i < fds.size(); ++i) {
        if (fds[i].revents == 0) continue;
        auto it = parked_.find(fds[i].fd);
        if (it == parked_.end() || !read_some(it->first, it->second)) continue;
        Parked& p = it->second;
        if (head_complete(p.head) || p.head.size() >= config_.max_head_bytes)
          ready.emplace_back(it->first, p.accepted, std::move(p.head));
        else
          ::close(it->first);
        parked_.erase(it);
      }
    }
    for (auto& [fd, accepted, head] : ready) ready_(fd, accepted, std::move(head));
    ready.clear();
  }
}

}  // namespace swatchd::server
