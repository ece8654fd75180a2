#include "server/worker_channel.hpp"

#include <poll.h>
#include <sys/socket.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace swatchd::server {
namespace {

// Waits until fd is ready for `events`, the deadline passes or the tick aborts.
IoOutcome wait_for(int fd, short events, Clock::time_point deadline, const Tick& tick) {
  for (;;) {
    const auto now = Clock::now();
    if (now >= deadline) return {IoStatus::Timeout, {}};
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    const int timeout_ms = int(std::min(left, kTickInterval).count()) + 1;
    pollfd p{fd, events, 0};
    const int n = ::poll(&p, 1, timeout_ms);
    if (n < 0 && errno != EINTR) return {IoStatus::Broken, std::strerror(errno)};
    if (n > 0) {
      if (p.revents & (events | POLLHUP | POLLERR)) return {};
      if (p.revents & POLLNVAL) return {IoStatus::Broken, "the socket is not open"};
    }
    if (tick && !tick()) return {IoStatus::Aborted, {}};
  }
}

// Reads exactly n bytes into dst.
IoOutcome read_exact(int fd, char* dst, std::size_t n, Clock::time_point deadline,
                     const Tick& tick) {
  std::size_t got = 0;
  while (got < n) {
    if (auto w = wait_for(fd, POLLIN, deadline, tick); !w.ok()) return w;
    const ssize_t r = ::recv(fd, dst + got, n - got, MSG_DONTWAIT);
    if (r == 0) return {IoStatus::Closed, {}};
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      if (errno == ECONNRESET) return {IoStatus::Closed, {}};
      return {IoStatus::Broken, std::strerror(errno)};
    }
    got += std::size_t(r);
  }
  return {};
}

}  // namespace

IoOutcome send_frame(int fd, std::string_view frame, Clock::time_point deadline, const Tick& tick) {
  std::size_t sent = 0;
  while (sent < frame.size()) {
    if (auto w = wait_for(fd, POLLOUT, deadline, tick); !w.ok()) return w;
    const ssize_t r =
        ::send(fd, frame.data() + sent, frame.size() - sent, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (r < 0) {
      if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) continue;
      if (errno == EPIPE || errno == ECONNRESET) return {IoStatus::Closed, {}};
      return {IoStatus::Broken, std::strerror(errno)};
    }
    sent += std::size_t(r);
  }
  return {};
}

IoOutcome receive_frame(int fd, std::uint64_t max_payload, Clock::time_point deadline,
                        ReceivedFrame& out, const Tick& tick) {
  char header[wire::kHeaderBytes];
  if (auto r = read_exact(fd, header, sizeof header, deadline, tick); !r.ok()) return r;
  auto h = wire::decode_header(std::string_view(header, sizeof header), max_payload);
  if (!h) return {IoStatus::Broken, h.error().detail};
  out.header = *h;
  out.payload.clear();
  // Address space for what the header claims, up to kReserve, taken without touching it: the
  // bytes written, so the memory used, grow with what arrives, and a payload within it (a
  // 64-swatch sheet's images are 16 MiB) is not copied again at each step. Past it, the
  // payload grows by doubling: a header's claim never makes one allocation larger than that.
  constexpr std::size_t kReserve = std::size_t(256) << 20;
  out.payload.reserve(std::min<std::uint64_t>(h->length, kReserve));
  constexpr std::size_t kStep = std::size_t(1) << 20;
  while (out.payload.size() < h->length) {
    const std::size_t have = out.payload.size();
    const std::size_t step = std::min<std::uint64_t>(h->length - have, std::max(kStep, have));
    out.payload.resize(have + step);
    if (auto r = read_exact(fd, out.payload.data() + have, step, deadline, tick); !r.ok()) return r;
  }
  return {};
}

}  // namespace swatchd::server
