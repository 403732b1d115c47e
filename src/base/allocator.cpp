#include "segue/base/allocator.h"

#include <cstdlib>  // defines __GLIBC__ on glibc systems (the check below needs a libc header first)
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace segue {
void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest allowed value on 64-bit
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}
}  // namespace segue
