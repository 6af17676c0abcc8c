// The AVX2 + FMA kernels (see simd_kernels.hpp). This file alone is compiled with -mavx2 -mfma,
// and everything in it but the two entry points has internal linkage.
#include "fusion/simd_kernels.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

namespace fusionmap::fusion::simd {

namespace {

/// Lanes 0..rem-1 set: the valid rows of a column's last, partial 4-row group.
__m256i tail_mask(int rem) {
  return _mm256_setr_epi64x(rem > 0 ? -1 : 0, rem > 1 ? -1 : 0, rem > 2 ? -1 : 0, 0);
}

/// A column of kGroups full 4-row groups and a masked tail of kRem rows, in registers.
template <int kGroups, int kRem>
struct Column {
  static constexpr int kPackets = kGroups + (kRem > 0 ? 1 : 0);
  __m256d p[kPackets];

  void load(const double* c, __m256i mask) {
    for (int g = 0; g < kGroups; ++g) p[g] = _mm256_loadu_pd(c + 4 * g);
    if constexpr (kRem > 0) p[kGroups] = _mm256_maskload_pd(c + 4 * kGroups, mask);
  }
  void fmadd(double s, const double* c, __m256i mask) {
    const __m256d b = _mm256_set1_pd(s);
    for (int g = 0; g < kGroups; ++g) p[g] = _mm256_fmadd_pd(b, _mm256_loadu_pd(c + 4 * g), p[g]);
    if constexpr (kRem > 0) p[kGroups] = _mm256_fmadd_pd(b, _mm256_maskload_pd(c + 4 * kGroups, mask), p[kGroups]);
  }
  void store(double* c, __m256i mask) const {
    for (int g = 0; g < kGroups; ++g) _mm256_storeu_pd(c + 4 * g, p[g]);
    if constexpr (kRem > 0) _mm256_maskstore_pd(c + 4 * kGroups, mask, p[kGroups]);
  }
};

template <int kGroups, int kRem>
void pattern_columns(const double* in, int ld_in, const int* row, const int* col, const double* coef, int entries,
                     int moving, double* out, int ld_out) {
  const __m256i mask = tail_mask(kRem);
  int e = 0;
  for (int i = 0; i < moving; ++i) {
    // Two accumulators, for alternate entries, halve the chain of dependent multiply-adds.
    Column<kGroups, kRem> acc, acc2;
    acc.load(in + i * ld_in, mask);
    for (auto& p : acc2.p) p = _mm256_setzero_pd();
    for (; e + 1 < entries && row[e + 1] == i; e += 2) {
      acc.fmadd(coef[e], in + col[e] * ld_in, mask);
      acc2.fmadd(coef[e + 1], in + col[e + 1] * ld_in, mask);
    }
    if (e < entries && row[e] == i) {
      acc.fmadd(coef[e], in + col[e] * ld_in, mask);
      ++e;
    }
    for (int g = 0; g < Column<kGroups, kRem>::kPackets; ++g) acc.p[g] = _mm256_add_pd(acc.p[g], acc2.p[g]);
    acc.store(out + i * ld_out, mask);
  }
}

/// Whole columns: A(r, c) -= sum_k U(r, k) V(c, k) + V(r, k) U(c, k), with the U and V products
/// in separate accumulators, started at zero and added to A last. Entry (c, r) then sums the very
/// products that (r, c) sums, in the same order, only swapped between the two accumulators, so a
/// symmetric A stays exactly symmetric without a mirror pass.
template <int kGroups, int kRem>
void rank2k_full(double* A, const double* U, const double* V, int k) {
  constexpr int n = 4 * kGroups + kRem;
  constexpr int kPackets = kGroups + (kRem > 0 ? 1 : 0);
  const __m256i mask = tail_mask(kRem);
  auto load = [&](const double* p, int g) {
    return (kRem > 0 && g == kGroups) ? _mm256_maskload_pd(p + 4 * g, mask) : _mm256_loadu_pd(p + 4 * g);
  };
  for (int c = 0; c < n; ++c) {
    double* a = A + c * n;
    __m256d acc[kPackets], acc2[kPackets];
    for (int g = 0; g < kPackets; ++g) acc[g] = acc2[g] = _mm256_setzero_pd();
    for (int kk = 0; kk < k; ++kk) {
      const double* u = U + kk * n;
      const double* v = V + kk * n;
      const __m256d vc = _mm256_set1_pd(v[c]), uc = _mm256_set1_pd(u[c]);
      for (int g = 0; g < kPackets; ++g) {
        acc[g] = _mm256_fnmadd_pd(load(u, g), vc, acc[g]);
        acc2[g] = _mm256_fnmadd_pd(load(v, g), uc, acc2[g]);
      }
    }
    for (int g = 0; g < kPackets; ++g) {
      const __m256d r = _mm256_add_pd(load(a, g), _mm256_add_pd(acc[g], acc2[g]));
      if (kRem > 0 && g == kGroups) {
        _mm256_maskstore_pd(a + 4 * g, mask, r);
      } else {
        _mm256_storeu_pd(a + 4 * g, r);
      }
    }
  }
}

/// Any other size: plain loops (still compiled for AVX2), then the mirror.
void mirror(double* A, int n) {
  for (int c = 1; c < n; ++c)
    for (int r = 0; r < c; ++r) A[c * n + r] = A[r * n + c];
}

void rank2k_lower_any(double* A, const double* U, const double* V, int n, int k) {
  for (int c = 0; c < n; ++c)
    for (int r = c; r < n; ++r) {
      double sum = 0.0;
      for (int kk = 0; kk < k; ++kk) sum += U[kk * n + r] * V[kk * n + c] + V[kk * n + r] * U[kk * n + c];
      A[c * n + r] -= sum;
    }
}

}  // namespace

void add_pattern_columns_avx2(const double* in, int rows, int ld_in, const int* row, const int* col,
                              const double* coef, int entries, int moving, double* out, int ld_out) {
  // The row counts the two motion models need get registers-only columns; others are not used.
  switch (rows) {
    case 15: return pattern_columns<3, 3>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 10: return pattern_columns<2, 2>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 9: return pattern_columns<2, 1>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 5: return pattern_columns<1, 1>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 16: return pattern_columns<4, 0>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 8: return pattern_columns<2, 0>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    case 4: return pattern_columns<1, 0>(in, ld_in, row, col, coef, entries, moving, out, ld_out);
    default: break;
  }
  for (int i = 0; i < moving; ++i) {  // Any other size: plain loops (still compiled for AVX2).
    int e = 0;
    while (e < entries && row[e] < i) ++e;
    for (int r = 0; r < rows; ++r) {
      double s = in[i * ld_in + r];
      for (int f = e; f < entries && row[f] == i; ++f) s += coef[f] * in[col[f] * ld_in + r];
      out[i * ld_out + r] = s;
    }
  }
}

void symmetric_rank2k_update_avx2(double* A, const double* U, const double* V, int n, int k) {
  switch (n) {
    case 15: return rank2k_full<3, 3>(A, U, V, k);
    case 10: return rank2k_full<2, 2>(A, U, V, k);
    default:
      rank2k_lower_any(A, U, V, n, k);
      mirror(A, n);
  }
}

}  // namespace fusionmap::fusion::simd

#else  // Built without AVX2: never called, since cpu_has_avx2_fma() is then false.

namespace fusionmap::fusion::simd {
void add_pattern_columns_avx2(const double*, int, int, const int*, const int*, const double*, int, int, double*, int) {}
void symmetric_rank2k_update_avx2(double*, const double*, const double*, int, int) {}
}  // namespace fusionmap::fusion::simd

#endif
