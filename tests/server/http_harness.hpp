// In-process HTTP server for tests: a real HttpServer on 127.0.0.1, ephemeral port, served by a
// thread; the destructor stops and joins it (cpp-httplib's own test pattern). Plus a raw-socket
// client for requests httplib::Client refuses to send (chunked, lying lengths, CRLF, stalls).
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <httplib.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "fake_renderer.hpp"
#include "loopback_server.hpp"
#include "server/http_server.hpp"
#include "server/swatch_service.hpp"

namespace swatchd::testkit {

class RunningServer {
 public:
  explicit RunningServer(server::HttpConfig http = {}, server::ServiceConfig service = {})
      : loop_(renderer_, std::move(http), std::move(service)) {}
  ~RunningServer() { renderer_.unblock(); }  // before loop_ stops the server and joins

  int port() const { return loop_.port(); }
  FakeRenderer& renderer() { return renderer_; }
  server::HttpServer& http() { return loop_.http(); }
  server::SwatchService& service() { return loop_.service(); }
  std::unique_ptr<httplib::Client> client(int read_timeout_s = 20) const {
    return loop_.client(read_timeout_s);
  }

 private:
  FakeRenderer renderer_;  // declared first: constructed before, destroyed after the server
  LoopbackServer loop_;
};

// A parsed raw HTTP/1.1 answer.
struct RawResponse {
  bool ok = false;  // a status line was received
  int status = 0;
  std::vector<std::pair<std::string, std::string>> headers;
  std::string head;  // status line + header block, verbatim
  std::string body;
  std::chrono::milliseconds elapsed{0};  // until the server closed (or the timeout)
  bool closed = false;                   // the server closed the connection

  std::optional<std::string> header(const std::string& name) const {
    for (const auto& [k, v] : headers) {
      if (k.size() == name.size() &&
          std::equal(k.begin(), k.end(), name.begin(), [](char a, char b) {
            return std::tolower(static_cast<unsigned char>(a)) ==
                   std::tolower(static_cast<unsigned char>(b));
          })) {
        return v;
      }
    }
    return std::nullopt;
  }
};

inline int connect_loopback(int port) {
  int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

inline bool send_all(int fd, const std::string& data) {
  std::size_t sent = 0;
  while (sent < data.size()) {
    ssize_t n = ::send(fd, data.data() + sent, data.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) return false;
    sent += static_cast<std::size_t>(n);
  }
  return true;
}

// Reads until the server closes or `timeout` passes, then parses what arrived.
inline RawResponse read_response(int fd, std::chrono::milliseconds timeout,
                                 std::chrono::steady_clock::time_point start) {
  RawResponse r;
  std::string data;
  const auto deadline = start + timeout;
  char buf[16384];
  for (;;) {
    auto left = std::chrono::duration_cast<std::chrono::microseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    timeval tv{static_cast<time_t>(left.count() / 1000000),
               static_cast<suseconds_t>(left.count() % 1000000)};
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n == 0) {
      r.closed = true;
      break;
    }
    if (n < 0) {
      if (errno == EINTR) continue;
      if (errno == ECONNRESET) r.closed = true;
      break;
    }
    data.append(buf, static_cast<std::size_t>(n));
  }
  r.elapsed = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - start);
  auto end = data.find("\r\n\r\n");
  if (data.rfind("HTTP/1.", 0) != 0 || end == std::string::npos) return r;
  r.head = data.substr(0, end + 2);
  r.body = data.substr(end + 4);
  r.ok = true;
  r.status = std::atoi(data.c_str() + 9);
  std::size_t pos = r.head.find("\r\n") + 2;
  while (pos < r.head.size()) {
    auto eol = r.head.find("\r\n", pos);
    std::string line = r.head.substr(pos, eol - pos);
    pos = eol + 2;
    auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.erase(0, 1);
    r.headers.emplace_back(line.substr(0, colon), value);
  }
  return r;
}

// One raw request: connect, send `request`, read until close.
inline RawResponse raw_request(int port, const std::string& request,
                               std::chrono::milliseconds timeout = std::chrono::seconds(10)) {
  const auto start = std::chrono::steady_clock::now();
  int fd = connect_loopback(port);
  if (fd < 0) return {};
  send_all(fd, request);
  RawResponse r = read_response(fd, timeout, start);
  ::close(fd);
  return r;
}

}  // namespace swatchd::testkit
