#include "core/heap.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace fusionmap {

bool keep_large_buffers_in_heap() {
#ifdef __GLIBC__
  // 32 MB is the largest mmap threshold every glibc accepts on 64-bit (2.31-2.34 refuse more).
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  // Only with the threshold set: alone, a fixed trim threshold would turn glibc's dynamic mmap
  // threshold off and leave it at 128 kB.
  return mmap_set && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
#else
  return false;
#endif
}

}  // namespace fusionmap
