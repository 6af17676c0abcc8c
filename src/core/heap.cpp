#include "core/heap.hpp"

#include <cstdlib>  // Defines __GLIBC__ on glibc: without a standard header before it, the test below is false.
#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace fusionmap {

bool keep_large_buffers_in_heap() {
#ifdef __GLIBC__
  // 64 MB holds the smoother's records and the runner's buffers of a 60 s run (measured: with
  // 32 MB `BM_SmoothingCostRatio` stays at 2.3x, with 64 MB 1.7x). glibc 2.26-2.34 refuse more
  // than 32 MB on 64-bit; there the largest they take.
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 64 << 20) == 1 || mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  // Only with the threshold set: alone, a fixed trim threshold would turn glibc's dynamic mmap
  // threshold off and leave it at 128 kB.
  return mmap_set && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
#else
  return false;
#endif
}

}  // namespace fusionmap
