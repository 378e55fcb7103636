// Backing the malloc heap with transparent huge pages. On this project's VMs
// the first touch of a 4 KiB page costs some 10 µs (a trap to the
// hypervisor), and a render touches tens of megabytes of fresh memory (its
// image, the blocks it expands): one 2 MiB page costs about what one small
// page does. The kernel's THP mode here is "madvise", so only ranges marked
// MADV_HUGEPAGE get them; this marks a stretch of the heap's top before
// anything is put there.
#pragma once
#include <cstddef>

namespace boxwood {

// Grows the heap by `bytes` of address space (none of it resident until
// touched), marks it for huge pages and keeps it: glibc's main arena then
// serves allocations up to 32 MiB from it. For one-shot processes (the heap's
// top then stays at least `bytes` long, never given back). A hint: on other
// C libraries or kernels nothing happens, and memory works the same.
void reserve_huge_heap(size_t bytes);

}  // namespace boxwood
