// Run-time choice of the AVX2 kernels. Compiled for baseline x86-64, like the rest of the build.
#include <atomic>

#include "fusion/simd_kernels.hpp"

namespace fusionmap::fusion::simd {

namespace {
bool detect() {
#if defined(FUSIONMAP_AVX2_KERNELS) && (defined(__GNUC__) || defined(__clang__)) && defined(__x86_64__)
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
#else
  return false;
#endif
}

std::atomic<bool>& enabled_flag() {
  static std::atomic<bool> flag{cpu_has_avx2_fma()};
  return flag;
}
}  // namespace

bool cpu_has_avx2_fma() {
  static const bool has = detect();
  return has;
}

bool simd_enabled() { return enabled_flag().load(std::memory_order_relaxed); }

void set_simd_enabled(bool on) { enabled_flag().store(on && cpu_has_avx2_fma(), std::memory_order_relaxed); }

}  // namespace fusionmap::fusion::simd
