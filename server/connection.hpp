// How swatchd holds a connection, below the routes (threat T9, docs/threats.md):
//   - exactly one request per connection, so an unread body can never be taken for the next
//     request;
//   - a per-recv read timeout, and a deadline for everything read on the connection (request
//     line, headers and body), so a slow sender cannot hold a worker;
//   - a lingering close: the answer, FIN, then a short drain of what the client still sends, so
//     a refused body does not turn the answer into a RST (RFC 9112 9.6);
//   - a bounded worker pool: at most max_pending accepted connections wait for a worker, past
//     that the accept loop waits (the kernel backlog takes over);
//   - a header gate (server/header_gate): a connection whose request head has not arrived waits
//     there, on one thread for all of them, and takes a worker only once its head is complete.
#pragma once

#include <httplib.h>

#include <chrono>
#include <cstddef>
#include <string>

#include "server/header_gate.hpp"

namespace swatchd::server {

// Told of each connection's request on the connection's thread: before its first byte is read,
// and once it has been answered, with the bytes read and written (server/observer.hpp). Every
// begin() is followed by end(), or by abandon() when an exception cut the request short.
class ConnectionObserver {
 public:
  virtual ~ConnectionObserver() = default;
  virtual void begin() = 0;
  virtual void end(std::size_t bytes_in, std::size_t bytes_out) = 0;
  virtual void abandon() = 0;
};

struct ConnectionConfig {
  std::chrono::milliseconds read_timeout{5000};            // per recv
  std::chrono::milliseconds write_timeout{5000};           // per send
  std::chrono::milliseconds request_read_deadline{60000};  // the whole request
  std::chrono::milliseconds linger_timeout{1000};          // drain after the answer
  std::size_t worker_threads = 1;
  std::size_t max_pending_connections = 64;
  std::size_t max_parked_connections = 512;  // still sending their heads (the header gate)
  std::size_t max_head_bytes = 32 * 1024;    // request line + headers; more: 431 (or httplib's 414)
  int listen_backlog = 1024;                 // the kernel's queue of connections not yet accepted
  ConnectionObserver* observer = nullptr;    // outlives the server when set
};

// httplib::Server with the connection handling above. Routes and handlers are set as usual.
class OneShotServer final : public httplib::Server {
 public:
  explicit OneShotServer(const ConnectionConfig& config);

  // After bind_to_port: the listening socket's backlog raised from httplib's compiled-in 5 to
  // listen_backlog, so that a burst of connections waits in the kernel instead of having its
  // SYNs dropped (and retried a second or more later). False if there is no bound socket.
  bool raise_backlog() const;

 private:
  bool process_and_close_socket(socket_t sock) override;
  // Reads and answers the request (`head`: its first bytes, already read), then closes.
  bool serve(int sock, std::chrono::steady_clock::time_point accepted, std::string head);
  void linger_and_close(int fd) const;

  const ConnectionConfig config_;
  httplib::TaskQueue* pool_ = nullptr;  // the pool httplib's listen() owns; set when it starts
  int listen_socket_ = -1;              // set by the socket options callback, before bind
  HeaderGate gate_;  // last: stopped (and its thread joined) before the members above go
};

}  // namespace swatchd::server
