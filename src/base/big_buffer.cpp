#include "segue/base/big_buffer.h"

#include <sys/mman.h>

#include <cstdlib>

namespace segue::detail {

namespace {
constexpr std::size_t kHuge = std::size_t{2} << 20;
constexpr std::size_t kThreshold = std::size_t{4} << 20;
std::size_t rounded(std::size_t bytes) { return (bytes + kHuge - 1) / kHuge * kHuge; }
}  // namespace

void* big_allocate(std::size_t bytes) {
  if (bytes < kThreshold) return ::operator new(bytes);
  void* p = std::aligned_alloc(kHuge, rounded(bytes));
  if (p == nullptr) throw std::bad_alloc();
  ::madvise(p, rounded(bytes), MADV_HUGEPAGE);  // advice only: failure changes nothing
  return p;
}

void big_deallocate(void* p, std::size_t bytes) noexcept {
  if (bytes < kThreshold) {
    ::operator delete(p);
  } else {
    std::free(p);
  }
}

}  // namespace segue::detail
