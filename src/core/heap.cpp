#include "core/heap.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace fusionmap {

void keep_large_buffers_in_heap() {
#ifdef __GLIBC__
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace fusionmap
