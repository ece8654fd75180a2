// server/render_gate: at most max_active renders, a bounded queue, a bounded wait.
#include <chrono>
#include <thread>

#include <gtest/gtest.h>

#include "server/render_gate.hpp"

namespace {

using namespace swatchd;
using namespace std::chrono_literals;

TEST(RenderGate, AdmitsUpToMaxThenRefusesWithoutQueue) {
  server::RenderGate gate(1, 0, 1s);
  auto a = gate.acquire();
  EXPECT_TRUE(static_cast<bool>(a));
  auto b = gate.acquire();
  EXPECT_FALSE(b);
  a.release();
  auto c = gate.acquire();
  EXPECT_TRUE(static_cast<bool>(c));
}

TEST(RenderGate, QueuedWaiterGetsTheFreedSlot) {
  server::RenderGate gate(1, 1, 5s);
  auto a = gate.acquire();
  bool got = false;
  std::thread t([&] { got = static_cast<bool>(gate.acquire()); });
  while (gate.waiting() < 1) std::this_thread::sleep_for(1ms);
  EXPECT_FALSE(gate.acquire());  // queue full
  a.release();
  t.join();
  EXPECT_TRUE(got);
  EXPECT_EQ(gate.active(), 0);
}

TEST(RenderGate, QueuedWaiterGivesUpAfterMaxWait) {
  server::RenderGate gate(1, 1, 50ms);
  auto a = gate.acquire();
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(gate.acquire());
  EXPECT_GE(std::chrono::steady_clock::now() - start, 40ms);
  EXPECT_EQ(gate.waiting(), 0);
}

}  // namespace
