#include "core/heap.hpp"

#include <cstdlib>  // Defines __GLIBC__ on glibc: without a standard header before it, the test below is false.
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace fusionmap {

bool keep_large_buffers_in_heap() {
#ifdef __GLIBC__
  // 64 MB, or 32 MB where glibc refuses more (2.26-2.34 on 64-bit). Both keep the smoother's
  // records of a 60 s run in the heap: set through glibc's tunables, either gave
  // `BM_SmoothingCostRatio` the same 16,600 page faults, against 55,000 without (2026-12-18).
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 64 << 20) == 1 || mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  // Only with the threshold set: alone, a fixed trim threshold would turn glibc's dynamic mmap
  // threshold off and leave it at 128 kB.
  return mmap_set && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
#else
  return false;
#endif
}

}  // namespace fusionmap
