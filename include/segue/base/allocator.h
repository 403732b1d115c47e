#pragma once
// Process-wide allocator policy for batch work (database builds, conversions of many files).
//
// glibc serves allocations above a (dynamic) threshold with fresh mmap()s and returns freed
// memory to the kernel at once, so every large buffer that grows or is rebuilt faults its pages in
// again; in a virtual machine a page fault costs several microseconds, and a database build spent
// a large share of its time there (docs/design_figures.md). keep_freed_memory() makes
// allocations up to 32 MiB come from the heap and keeps up to `keep_bytes` of freed memory for
// reuse; peak memory stays what it was (the heap is reused, not grown). The CLI calls it at
// start-up with 1 GiB; the viewer with 128 MiB (a frame's buffers, under software GL, were
// otherwise faulted in again every frame: 4 or 16 ms a frame by the heap's history), so it
// does not hold on to the peak of a database build. No effect on other C libraries.
#include <cstddef>

namespace segue {
void keep_freed_memory(std::size_t keep_bytes = std::size_t{1} << 30);
}  // namespace segue
