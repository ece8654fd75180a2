#include "server/heap_policy.hpp"

#include <malloc.h>

#include <algorithm>
#include <climits>

namespace swatchd::server {

void keep_freed_heap(std::size_t kept_free, int max_arenas) {
  (void)::mallopt(M_MMAP_THRESHOLD, 32 << 20);
  (void)::mallopt(M_TRIM_THRESHOLD, int(std::min<std::size_t>(kept_free, INT_MAX)));
  if (max_arenas > 0) (void)::mallopt(M_ARENA_MAX, max_arenas);
}

}  // namespace swatchd::server
