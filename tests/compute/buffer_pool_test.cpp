// compute/vulkan_device.hpp's pool of freed buffers: bounded, the oldest dropped first, and a
// lower bound applied at once (a worker sets it from its resident cap, compute/renderer.hpp).
#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <vector>

#include "compute/vulkan_device.hpp"

namespace {

using namespace swatchd::compute;

constexpr std::size_t kMiB = std::size_t(1) << 20;

TEST(BufferPool, IdleBuffersStayWithinTheBoundAndTheOldestGoFirst) {
  auto device = Device::create("");  // its own: the bound is per device
  ASSERT_TRUE(device) << device.error().detail;
  Device& d = **device;
  d.set_max_idle_buffer_bytes(3 * kMiB);
  std::vector<std::unique_ptr<Buffer>> buffers;
  std::vector<void*> data;
  for (int i = 0; i < 4; ++i) {
    auto b = d.create_buffer(kMiB);
    ASSERT_TRUE(b) << b.error().detail;
    data.push_back((*b)->data());
    buffers.push_back(std::move(*b));
  }
  for (auto& b : buffers) d.recycle(std::move(b));
  EXPECT_EQ(d.idle_buffer_bytes(), 3 * kMiB);  // the first one recycled was dropped

  auto again = d.create_buffer(kMiB);
  ASSERT_TRUE(again);
  EXPECT_TRUE(std::set<void*>(data.begin() + 1, data.end()).count((*again)->data()))
      << "a recycled buffer is one of the three kept";
  EXPECT_EQ(d.idle_buffer_bytes(), 2 * kMiB);

  auto big = d.create_buffer(4 * kMiB);  // over the bound: never kept
  ASSERT_TRUE(big);
  d.recycle(std::move(*big));
  EXPECT_EQ(d.idle_buffer_bytes(), 2 * kMiB);

  d.set_max_idle_buffer_bytes(kMiB);
  EXPECT_EQ(d.idle_buffer_bytes(), kMiB);
  d.set_max_idle_buffer_bytes(0);
  EXPECT_EQ(d.idle_buffer_bytes(), 0u);
}

}  // namespace
