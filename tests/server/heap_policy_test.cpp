// server/heap_policy: a block the size of a 64-swatch reply comes from the heap, not a mapping of
// its own, and once freed stays in the heap for the next request (mallinfo2's account).
#include "server/heap_policy.hpp"

#include <malloc.h>

#include <cstdlib>
#include <cstring>

#include <gtest/gtest.h>

namespace {

TEST(HeapPolicy, AReplySizedBlockIsHeapAndStaysThereWhenFreed) {
  constexpr std::size_t kReply = std::size_t(16) << 20;
  swatchd::server::keep_freed_heap(std::size_t(64) << 20, 0);
  const std::size_t mapped_before = mallinfo2().hblkhd;
  void* block = std::malloc(kReply);
  ASSERT_NE(block, nullptr);
  std::memset(block, 1, kReply);  // its pages faulted in, as a reply's are
  EXPECT_LT(mallinfo2().hblkhd, mapped_before + kReply) << "the block was mapped on its own";
  std::free(block);
  EXPECT_GE(mallinfo2().fordblks, kReply) << "the freed block went back to the kernel";
}

}  // namespace
