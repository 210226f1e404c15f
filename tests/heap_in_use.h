// Bytes the allocator has handed out and not had back, for tests that measure what a structure
// costs the heap: glibc's mallinfo2, or under ASan (whose allocator replaces glibc's,
// scripts/sanitize.sh) its own count of the bytes in use.
#pragma once

#include <malloc.h>

#include <cstddef>

#if defined(__SANITIZE_ADDRESS__)
// The sanitizer runtime's count (sanitizer/allocator_interface.h, which g++ 12 does not ship).
extern "C" std::size_t __sanitizer_get_current_allocated_bytes();
#endif

namespace kdrrf::testing {

inline std::size_t heapInUse() {
#if defined(__SANITIZE_ADDRESS__)
  return __sanitizer_get_current_allocated_bytes();
#else
  return mallinfo2().uordblks;
#endif
}

}  // namespace kdrrf::testing
