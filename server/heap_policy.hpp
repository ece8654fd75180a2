// How much freed memory a process keeps in its heap instead of giving it back to the kernel.
// A request's images are large (a 64-swatch batch: 16 MiB of display pixels read back, sent,
// received, decoded, assembled into a sheet and PNG-filtered), allocated and freed once per
// request. By default glibc maps each such block from the kernel and unmaps or trims it when
// freed, so every request faulted its pages in anew: on our VMs about 10 us a page, 40 ms per
// 16 MiB copy. Kept in the heap, the next request reuses them (docs/performance.md, ninth
// session).
#pragma once

#include <cstddef>

namespace swatchd::server {

// Blocks under 32 MiB (glibc's largest threshold) come from the heap; up to `kept_free` bytes
// of free memory stay at the top of each arena; at most `max_arenas` arenas (0: glibc's
// default, 8 per core), so that what is kept is bounded by max_arenas x kept_free. Call before
// the process starts threads.
void keep_freed_heap(std::size_t kept_free, int max_arenas);

}  // namespace swatchd::server
