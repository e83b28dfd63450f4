#include "io/guards/heap_reuse.hpp"

#include <cstdlib>  // defines __GLIBC__ where the C library is glibc

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace relrad {

void keep_freed_heap_memory() {
#if defined(__GLIBC__)
  // Setting either also ends glibc's sliding threshold, which would otherwise start at 128 kB.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

}  // namespace relrad
