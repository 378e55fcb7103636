// Faulting fresh memory in before it is written: one system call maps every
// page of a large buffer, where writing it would trap once a page (on this
// project's VMs a trap costs more than the kernel's work for the page).
#pragma once
#include <cstddef>

namespace boxwood {

// Asks the kernel to map the whole pages of [p, p + bytes) writable now. A
// hint: where it is not supported nothing happens, and the memory works the same.
void prefault(void* p, size_t bytes);

}  // namespace boxwood
