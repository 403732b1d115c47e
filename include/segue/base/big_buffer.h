#pragma once
// An allocator for the large frame arrays (BVH values, clip channels). Blocks of 4 MiB and more
// are 2 MiB aligned and advised for transparent huge pages: on this project's VMs a 4 KiB page
// fault costs microseconds, and a 100,000-frame clip otherwise spends more time faulting in fresh
// memory than parsing (docs/design_figures.md). Smaller blocks use operator new.
#include <cstddef>
#include <new>
#include <vector>

namespace segue {

namespace detail {
void* big_allocate(std::size_t bytes);
void big_deallocate(void* p, std::size_t bytes) noexcept;
}  // namespace detail

template <typename T>
struct BigBufferAllocator {
  using value_type = T;
  BigBufferAllocator() = default;
  template <typename U>
  BigBufferAllocator(const BigBufferAllocator<U>&) noexcept {}  // NOLINT(google-explicit-constructor)
  T* allocate(std::size_t n) { return static_cast<T*>(detail::big_allocate(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { detail::big_deallocate(p, n * sizeof(T)); }
  template <typename U>
  friend bool operator==(const BigBufferAllocator&, const BigBufferAllocator<U>&) noexcept {
    return true;
  }
};

template <typename T>
using BigVector = std::vector<T, BigBufferAllocator<T>>;

}  // namespace segue
