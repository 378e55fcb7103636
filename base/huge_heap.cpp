#include "base/huge_heap.h"

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace boxwood {

void reserve_huge_heap(size_t bytes) {
#if defined(__GLIBC__) && defined(MADV_HUGEPAGE) && !defined(__SANITIZE_ADDRESS__) && \
    !defined(__SANITIZE_THREAD__)
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  constexpr int kMmapThreshold = 32 << 20;  // glibc's largest: bigger blocks are mapped alone
  // Allocations below the threshold come from the heap (a fixed threshold also
  // stops glibc moving it), and the top keeps `bytes` spare when trimmed.
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) != 1) return;
  if (mallopt(M_TOP_PAD, static_cast<int>(bytes)) != 1) return;
  if (mallopt(M_TRIM_THRESHOLD, static_cast<int>(bytes) * 2) != 1) return;
  // The next growth of the heap takes `bytes` more: force it with a block
  // larger than the top's free space, then give that back.
  auto before = reinterpret_cast<uintptr_t>(sbrk(0));
  size_t spare = mallinfo2().keepcost;
  if (spare + 4096 >= kMmapThreshold) return;
  void* volatile p = std::malloc(spare + 4096);  // volatile: kept though unused
  auto after = reinterpret_cast<uintptr_t>(sbrk(0));
  std::free(p);
  if (after <= before) return;  // the heap did not grow (mapped elsewhere)
  uintptr_t lo = (before + kHuge - 1) & ~(kHuge - 1), hi = after & ~(kHuge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#else
  (void)bytes;
#endif
}

}  // namespace boxwood
