#include "segue/base/allocator.h"

#include <algorithm>
#include <cstdlib>  // defines __GLIBC__ on glibc systems (the check below needs a libc header first)
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace segue {
void keep_freed_memory(std::size_t keep_bytes) {
#if defined(__GLIBC__)
  const int keep = static_cast<int>(std::min<std::size_t>(keep_bytes, std::size_t{1} << 30));
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value on 64-bit
  mallopt(M_TRIM_THRESHOLD, keep);
  mallopt(M_TOP_PAD, std::min(64 << 20, keep / 2));
#else
  (void)keep_bytes;
#endif
}
}  // namespace segue
