// The heap settings the CLI and the benchmarks start with.
#include <gtest/gtest.h>

#include <cstdlib>

#include "core/heap.hpp"

namespace fusionmap {

// On glibc the settings must take: a build in which the glibc branch is compiled out (as once,
// when heap.cpp tested __GLIBC__ before any header had defined it) fails here.
TEST(Heap, GlibcTakesTheLargeBufferSettings) {
#ifdef __GLIBC__
  EXPECT_TRUE(keep_large_buffers_in_heap());
#else
  EXPECT_FALSE(keep_large_buffers_in_heap());
#endif
}

}  // namespace fusionmap
