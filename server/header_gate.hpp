// Holds accepted connections whose request head (request line and headers) has not arrived yet,
// on one thread of its own, so that slow senders never occupy a worker thread (threat T9,
// docs/threats.md): a hundred connections that each send half a header cost a hundred idle
// sockets and buffers, while /healthz and /readyz are answered by free workers at once.
//
// The gate reads what arrives into the connection's buffer and hands the connection on, with the
// bytes read so far, once the head is complete (a blank line) or the buffer is full (too long a
// head: httplib answers it). A connection that goes quiet for `idle_timeout`, takes longer than
// `deadline` since it was accepted, or closes before its head is complete is closed: it has not
// sent a request, so there is nothing to answer. Past `max_parked`, the connection parked longest
// is closed to make room.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>

namespace swatchd::server {

class HeaderGate {
 public:
  using Clock = std::chrono::steady_clock;
  struct Config {
    std::chrono::milliseconds idle_timeout{5000};  // no byte for this long: closed
    std::chrono::milliseconds deadline{60000};     // since accept, for the whole head
    std::size_t max_parked = 512;
    std::size_t max_head_bytes = 32 * 1024;
  };
  // Called on the gate's thread with a connection whose head arrived, the time it was accepted
  // and the bytes read from it so far. It owns the descriptor from then on.
  using Ready = std::function<void(int fd, Clock::time_point accepted, std::string head)>;

  HeaderGate(const Config& config, Ready ready);
  ~HeaderGate();  // stop()
  HeaderGate(const HeaderGate&) = delete;
  HeaderGate& operator=(const HeaderGate&) = delete;

  // Takes `fd` (with `head`, bytes already read from it) until its head is complete. False once
  // the gate has stopped: the caller keeps the connection, and `head`, and serves it itself.
  bool park(int fd, Clock::time_point accepted, std::string&& head);
  // Closes every parked connection and ends the thread; park() is refused from then on.
  void stop();

  std::size_t parked() const;

  // True when `bytes` hold a whole request head: a line break, a blank line ("\r\n\r\n", or the
  // bare "\n\n" httplib also accepts).
  static bool head_complete(const std::string& bytes);

 private:
  struct Parked {
    Clock::time_point accepted, last_byte;
    std::string head;
  };
  void run();
  void wake();
  // Reads what `fd` has; true when the connection is done with the gate (ready or closed).
  bool read_some(int fd, Parked& p);
  Clock::time_point expiry(const Parked& p) const;

  const Config config_;
  const Ready ready_;
  mutable std::mutex mutex_;
  std::map<int, Parked> parked_;  // by descriptor
  bool stopping_ = false;
  int wake_fd_ = -1;  // an eventfd: park() and stop() interrupt the poll
  std::thread thread_;
};

}  // namespace swatchd::server
