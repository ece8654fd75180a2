// Slow request heads (threat T9, docs/threats.md): the header gate on its own, then the server
// answering /healthz and /readyz at once while a hundred connections each hold half a header.
#include "server/header_gate.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "http_harness.hpp"

namespace {

using swatchd::server::HeaderGate;
using swatchd::testkit::connect_loopback;
using swatchd::testkit::RawResponse;
using swatchd::testkit::read_response;
using swatchd::testkit::RunningServer;
using swatchd::testkit::send_all;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

struct SocketPair {
  int client = -1, server = -1;
  SocketPair() {
    int fds[2];
    if (::socketpair(AF_UNIX, SOCK_STREAM, 0, fds) == 0) {
      client = fds[0];
      server = fds[1];
    }
  }
  ~SocketPair() {
    if (client >= 0) ::close(client);
  }
};

// What the gate handed on, for the test thread to wait for.
struct Handed {
  std::mutex mutex;
  std::vector<std::string> heads;
  std::vector<int> fds;
  HeaderGate::Ready ready() {
    return [this](int fd, Clock::time_point, std::string head) {
      std::lock_guard lock(mutex);
      heads.push_back(std::move(head));
      fds.push_back(fd);
    };
  }
  std::size_t count() {
    std::lock_guard lock(mutex);
    return heads.size();
  }
  bool wait_for(std::size_t n, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (count() < n && Clock::now() < end) std::this_thread::sleep_for(5ms);
    return count() >= n;
  }
  ~Handed() {
    for (int fd : fds) ::close(fd);
  }
};

// True once the peer of `fd` has closed it (recv returns 0) within `timeout`.
bool closed_by_peer(int fd, std::chrono::milliseconds timeout) {
  const auto end = Clock::now() + timeout;
  char c;
  do {
    if (::recv(fd, &c, 1, MSG_DONTWAIT) == 0) return true;
    std::this_thread::sleep_for(5ms);
  } while (Clock::now() < end);
  return false;
}

TEST(HeaderGate, AHeadIsCompleteAtItsBlankLine) {
  EXPECT_TRUE(HeaderGate::head_complete("GET / HTTP/1.1\r\nHost: x\r\n\r\n"));
  EXPECT_TRUE(HeaderGate::head_complete("GET / HTTP/1.1\nHost: x\n\nbody"));
  EXPECT_FALSE(HeaderGate::head_complete("GET / HTTP/1.1\r\nHost: x\r\n"));
  EXPECT_FALSE(HeaderGate::head_complete(""));
}

TEST(HeaderGate, HandsOnAConnectionWithEveryByteOnceItsHeadIsComplete) {
  Handed handed;
  HeaderGate gate({}, handed.ready());
  SocketPair s;
  ASSERT_GE(s.server, 0);
  ASSERT_TRUE(gate.park(s.server, Clock::now(), std::string("GET /heal")));
  ASSERT_TRUE(send_all(s.client, "thz HTTP/1.1\r\nHo"));
  std::this_thread::sleep_for(50ms);
  EXPECT_EQ(handed.count(), 0u) << "handed on before the blank line";
  ASSERT_TRUE(send_all(s.client, "st: x\r\n\r\n{\"body\""));
  ASSERT_TRUE(handed.wait_for(1, 2s));
  EXPECT_EQ(handed.heads[0], "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n{\"body\"");
  EXPECT_EQ(gate.parked(), 0u);
}

TEST(HeaderGate, ClosesAConnectionThatGoesQuietOrOutlivesTheDeadline) {
  Handed handed;
  HeaderGate::Config config;
  config.idle_timeout = 200ms;
  config.deadline = 600ms;
  HeaderGate gate(config, handed.ready());
  SocketPair quiet, drip;
  const auto start = Clock::now();
  ASSERT_TRUE(gate.park(quiet.server, start, std::string("GET / HTTP/1.1\r\n")));
  ASSERT_TRUE(gate.park(drip.server, start, std::string("GET / HTTP/1.1\r\n")));
  // A byte every 50 ms is never quiet for 200 ms, but the head is not done by 600 ms; the
  // connection that sends nothing is closed at 200 ms.
  bool drip_closed = false, quiet_closed = false;
  Clock::duration quiet_at{}, drip_at{};
  while (!drip_closed && Clock::now() - start < 3s) {
    send_all(drip.client, "X");
    drip_closed = closed_by_peer(drip.client, 50ms);
    if (drip_closed) drip_at = Clock::now() - start;
    if (!quiet_closed && closed_by_peer(quiet.client, 0ms)) {
      quiet_closed = true;
      quiet_at = Clock::now() - start;
    }
  }
  EXPECT_TRUE(quiet_closed);
  EXPECT_GE(quiet_at, 180ms);
  EXPECT_LT(quiet_at, 550ms);
  EXPECT_TRUE(drip_closed);
  EXPECT_GE(drip_at, 550ms);
  EXPECT_LT(drip_at, 1500ms);
  EXPECT_EQ(handed.count(), 0u);
}

TEST(HeaderGate, ClosesAConnectionThatEndsBeforeItsHeadAndHandsOnAnOverlongOne) {
  Handed handed;
  HeaderGate::Config config;
  config.max_head_bytes = 1024;
  HeaderGate gate(config, handed.ready());
  SocketPair ends, overlong;
  ASSERT_TRUE(gate.park(ends.server, Clock::now(), std::string("GET / HT")));
  ::shutdown(ends.client, SHUT_WR);
  EXPECT_TRUE(closed_by_peer(ends.client, 2s));
  ASSERT_TRUE(gate.park(overlong.server, Clock::now(), std::string("GET / HTTP/1.1\r\n")));
  ASSERT_TRUE(send_all(overlong.client, "X-Big: " + std::string(4000, 'a')));
  ASSERT_TRUE(handed.wait_for(1, 2s)) << "an overlong head is httplib's to refuse";
  EXPECT_EQ(handed.heads[0].size(), 1024u);
}

TEST(HeaderGate, PastItsCapacityTheLongestParkedConnectionMakesRoom) {
  Handed handed;
  HeaderGate::Config config;
  config.max_parked = 2;
  HeaderGate gate(config, handed.ready());
  SocketPair a, b, c;
  const auto t = Clock::now();
  ASSERT_TRUE(gate.park(a.server, t, std::string("G")));
  ASSERT_TRUE(gate.park(b.server, t + 1ms, std::string("G")));
  ASSERT_TRUE(gate.park(c.server, t + 2ms, std::string("G")));
  EXPECT_EQ(gate.parked(), 2u);
  EXPECT_TRUE(closed_by_peer(a.client, 1s));
  EXPECT_FALSE(closed_by_peer(b.client, 100ms));
}

TEST(HeaderGate, StopClosesWhatItHoldsAndRefusesMore) {
  Handed handed;
  HeaderGate gate({}, handed.ready());
  SocketPair a, b;
  ASSERT_TRUE(gate.park(a.server, Clock::now(), std::string("GET")));
  gate.stop();
  EXPECT_TRUE(closed_by_peer(a.client, 1s));
  std::string head = "GET";
  EXPECT_FALSE(gate.park(b.server, Clock::now(), std::move(head)));
  EXPECT_EQ(head, "GET") << "a refused park leaves the caller its bytes";
  ::close(b.server);
}

// The threat itself: a hundred connections each send half a header and wait. They hold no
// worker thread, so the probes a Kubernetes kubelet sends are answered within 100 ms.
TEST(HeaderGate, HealthAndReadinessAnswerWithin100msWhileAHundredHeadsAreHalfSent) {
  RunningServer s;
  std::vector<int> slow;
  const auto connecting = Clock::now();
  for (int i = 0; i < 100; ++i) {
    const int fd = connect_loopback(s.port());
    ASSERT_GE(fd, 0);
    ASSERT_TRUE(send_all(fd, "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Slow: "));
    slow.push_back(fd);
  }
  // The listen backlog holds the burst: no SYN waited for a retransmission (1 s and more).
  EXPECT_LT(Clock::now() - connecting, 900ms);
  std::this_thread::sleep_for(300ms);  // each accepted and waiting for the rest of its head
  std::vector<long> ms;
  for (const char* target : {"/healthz", "/readyz"}) {
    for (int k = 0; k < 5; ++k) {
      const auto start = Clock::now();
      const int fd = connect_loopback(s.port());
      ASSERT_GE(fd, 0);
      ASSERT_TRUE(send_all(fd, std::string("GET ") + target + " HTTP/1.1\r\nHost: x\r\n\r\n"));
      const RawResponse r = read_response(fd, 3s, start);
      ::close(fd);
      EXPECT_EQ(r.status, 200) << target << " " << r.head;
      ms.push_back(long(r.elapsed.count()));
    }
  }
  std::sort(ms.begin(), ms.end());
  EXPECT_LT(ms.back(), 100) << "slowest probe, ms; median " << ms[ms.size() / 2];
  // The slow ones were held, not refused: each is still open, waiting for its head.
  int open = 0;
  for (int fd : slow) {
    char c;
    open += ::recv(fd, &c, 1, MSG_DONTWAIT) < 0 && errno == EAGAIN;
    ::close(fd);
  }
  EXPECT_EQ(open, 100);
}

// The listening socket takes SO_REUSEADDR, not httplib's default SO_REUSEPORT: a second server
// on the same port fails to bind instead of silently sharing the first one's connections.
TEST(HeaderGate, ASecondServerCannotBindTheSamePort) {
  RunningServer s;
  swatchd::testkit::FakeRenderer renderer;
  swatchd::server::SwatchService service(renderer, {});
  swatchd::server::HttpServer second(service, {});
  EXPECT_FALSE(second.bind_to_port("127.0.0.1", s.port()));
}

}  // namespace
