#pragma once
// Process-wide allocator policy for batch work (database builds, conversions of many files).
//
// glibc serves allocations above a (dynamic) threshold with fresh mmap()s and returns freed
// memory to the kernel at once, so every large buffer that grows or is rebuilt faults its pages in
// again; in a virtual machine a page fault costs several microseconds, and a database build spent
// a large share of its time there (docs/design_figures.md). keep_freed_memory() makes
// allocations up to 32 MiB come from the heap and keeps up to 1 GiB of freed memory for reuse;
// peak memory stays what it was (the heap is reused, not grown). The CLI calls it at start-up; a
// long-running interactive program should not (it would hold on to its peak). No effect on other
// C libraries.
namespace segue {
void keep_freed_memory();
}  // namespace segue
