// The AVX2 + FMA kernels (see simd_kernels.hpp). This file alone is compiled with -mavx2 -mfma,
// and everything in it but the three entry points has internal linkage.
#include "fusion/simd_kernels.hpp"

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>

#include <utility>  // Only std::integer_sequence, a compile-time type: no code of it is emitted here.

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
  void zero() {
    for (auto& q : p) q = _mm256_setzero_pd();
  }
  void add(const Column& o) {
    for (int g = 0; g < kPackets; ++g) p[g] = _mm256_add_pd(p[g], o.p[g]);
  }
  void store(double* c, __m256i mask) const {
    for (int g = 0; g < kGroups; ++g) _mm256_storeu_pd(c + 4 * g, p[g]);
    if constexpr (kRem > 0) _mm256_maskstore_pd(c + 4 * kGroups, mask, p[kGroups]);
  }
};

/// Entries of row i of the pattern: [row_begin(i), row_begin(i + 1)).
template <class Pat>
constexpr int row_begin(int i) {
  int e = 0;
  while (e < Pat::kEntries && Pat::kRow[e] < i) ++e;
  return e;
}

/// Entries E..End-1 of one row: multiply-adds at compile-time offsets, alternating between two
/// accumulators (which halves the chain of dependent multiply-adds).
template <class Pat, int kGroups, int kRem, int E, int End, bool kFirst = true>
void row_entries(const double* in, const double* coef, Column<kGroups, kRem>& a, Column<kGroups, kRem>& b,
                 __m256i mask) {
  if constexpr (E < End) {
    constexpr int ld = 4 * kGroups + kRem;
    (kFirst ? a : b).fmadd(coef[E], in + Pat::kCol[E] * ld, mask);
    row_entries<Pat, kGroups, kRem, E + 1, End, !kFirst>(in, coef, a, b, mask);
  }
}

template <class Pat, int kGroups, int kRem, int I>
void pattern_row(const double* in, const double* coef, double* out, __m256i mask) {
  constexpr int ld = 4 * kGroups + kRem;
  Column<kGroups, kRem> a, b;
  a.load(in + I * ld, mask);
  b.zero();
  row_entries<Pat, kGroups, kRem, row_begin<Pat>(I), row_begin<Pat>(I + 1)>(in, coef, a, b, mask);
  a.add(b);
  a.store(out + I * ld, mask);
}

/// out.col(i) = in.col(i) + sum over row i's entries of coef[e] * in.col(kCol[e]), i < moving rows,
/// with the pattern known at compile time, so it unrolls into straight-line multiply-adds at fixed
/// offsets. Columns have kGroups * 4 + kRem rows, which is also the leading dimension.
template <class Pat, int kGroups, int kRem, int... I>
void pattern_rows(const double* in, const double* coef, double* out, std::integer_sequence<int, I...>) {
  const __m256i mask = tail_mask(kRem);
  (pattern_row<Pat, kGroups, kRem, I>(in, coef, out, mask), ...);
}

template <class Pat, int kGroups, int kRem>
void pattern_columns(const double* in, const double* coef, double* out) {
  pattern_rows<Pat, kGroups, kRem>(in, coef, out, std::make_integer_sequence<int, Pat::kMovingRows>{});
}

/// a += -(U V^T + V U^T)'s column c, with the U and V products in separate accumulators started at
/// zero. Entry (c, r) then sums the very products that (r, c) sums, in the same order, only
/// swapped between the two accumulators, so a symmetric A stays exactly symmetric.
/// Always inlined: a Column returned from a call goes through memory (measured: this function
/// out of line took half the 3D filter's time).
template <int kGroups, int kRem>
[[gnu::always_inline]] inline void add_rank2k_column(Column<kGroups, kRem>& a, const double* U, const double* V,
                                                     int k, int c, __m256i mask) {
  constexpr int n = 4 * kGroups + kRem;
  Column<kGroups, kRem> acc, acc2;
  acc.zero();
  acc2.zero();
  for (int kk = 0; kk < k; ++kk) {
    acc.fmadd(-V[kk * n + c], U + kk * n, mask);
    acc2.fmadd(-U[kk * n + c], V + kk * n, mask);
  }
  acc.add(acc2);
  a.add(acc);
}

/// Whole columns: A(r, c) -= sum_k U(r, k) V(c, k) + V(r, k) U(c, k), added to A last.
template <int kGroups, int kRem>
void rank2k_full(double* A, const double* U, const double* V, int k) {
  constexpr int n = 4 * kGroups + kRem;
  const __m256i mask = tail_mask(kRem);
  for (int c = 0; c < n; ++c) {
    Column<kGroups, kRem> a;
    a.load(A + c * n, mask);
    add_rank2k_column<kGroups, kRem>(a, U, V, k, c, mask);
    a.store(A + c * n, mask);
  }
}

/// a += (U U^T)'s column c. Entry (r, c) sums U(r, k) U(c, k) over k, and (c, r) the same
/// products in the same order, so the sum keeps A exactly symmetric.
template <int kGroups, int kRem>
[[gnu::always_inline]] inline void add_rankk_column(Column<kGroups, kRem>& a, const double* U, int k, int c,
                                                    __m256i mask) {
  constexpr int n = 4 * kGroups + kRem;
  Column<kGroups, kRem> acc;
  acc.zero();
  for (int kk = 0; kk < k; ++kk) acc.fmadd(U[kk * n + c], U + kk * n, mask);
  a.add(acc);
}

/// Both Joseph steps per column: A's column plus the K-E terms first, then U U^T (the R term).
template <int kGroups, int kRem>
void joseph_full(double* A, const double* K, const double* E, const double* U, int m) {
  constexpr int n = 4 * kGroups + kRem;
  const __m256i mask = tail_mask(kRem);
  for (int c = 0; c < n; ++c) {
    Column<kGroups, kRem> a;
    a.load(A + c * n, mask);
    add_rank2k_column<kGroups, kRem>(a, K, E, m, c, mask);
    add_rankk_column<kGroups, kRem>(a, U, m, c, mask);
    a.store(A + c * n, mask);
  }
}

/// K = G S^-1, x += K y, E = G - K Sx / 2 and (with L) U = K L for 15-row columns, each output
/// column a few multiply-adds of whole columns.
void gain_15(const double* G, const double* Sx, const double* L, const double* S_inv, const double* y, int m,
             double* K, double* E, double* U, double* x) {
  constexpr int n = 15;
  const __m256i mask = tail_mask(3);
  Column<3, 3> xs;
  xs.load(x, mask);
  for (int j = 0; j < m; ++j) {
    Column<3, 3> kj;
    kj.zero();
    for (int l = 0; l < m; ++l) kj.fmadd(S_inv[j * m + l], G + l * n, mask);  // S^-1(l, j).
    kj.store(K + j * n, mask);
    xs.fmadd(y[j], K + j * n, mask);
  }
  xs.store(x, mask);
  for (int j = 0; j < m; ++j) {
    Column<3, 3> ej;
    ej.load(G + j * n, mask);
    for (int l = 0; l < m; ++l) ej.fmadd(-0.5 * Sx[j * m + l], K + l * n, mask);  // -Sx(l, j) / 2.
    ej.store(E + j * n, mask);
    if (!L) continue;
    Column<3, 3> uj;
    uj.zero();
    for (int l = j; l < m; ++l) uj.fmadd(L[j * m + l], K + l * n, mask);  // L(l, j), lower triangular.
    uj.store(U + j * n, mask);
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

bool pattern_columns_avx2(patterns::PatternId pattern, const double* in, int rows, const double* coef, double* out) {
  using patterns::Full3D;
  using patterns::Planar;
  if (pattern == patterns::PatternId::kFull3D && rows == Full3D::kDim) return pattern_columns<Full3D, 3, 3>(in, coef, out), true;
  if (pattern == patterns::PatternId::kFull3D && rows == Full3D::kMovingRows) return pattern_columns<Full3D, 2, 1>(in, coef, out), true;
  if (pattern == patterns::PatternId::kPlanar && rows == Planar::kDim) return pattern_columns<Planar, 2, 2>(in, coef, out), true;
  if (pattern == patterns::PatternId::kPlanar && rows == Planar::kMovingRows) return pattern_columns<Planar, 1, 1>(in, coef, out), true;
  return false;
}

bool gain_update_avx2(const double* G, const double* Sx, const double* L, const double* S_inv, const double* y, int n,
                      int m, double* K, double* E, double* U, double* x) {
  if (n != 15) return false;
  gain_15(G, Sx, L, S_inv, y, m, K, E, U, x);
  return true;
}

void joseph_update_avx2(double* A, const double* K, const double* E, const double* U, int n, int m) {
  if (n == 15) return joseph_full<3, 3>(A, K, E, U, m);
  symmetric_rank2k_update_avx2(A, K, E, n, m);
  for (int c = 0; c < n; ++c)  // Any other size: plain loops, lower triangle, then the mirror.
    for (int r = c; r < n; ++r) {
      double sum = 0.0;
      for (int kk = 0; kk < m; ++kk) sum += U[kk * n + r] * U[kk * n + c];
      A[c * n + r] += sum;
    }
  mirror(A, n);
}

void symmetric_rank2k_update_avx2(double* A, const double* U, const double* V, int n, int k) {
  switch (n) {
    case 15: return rank2k_full<3, 3>(A, U, V, k);  // The 3D filter's size; others are not on a hot path.
    default:
      rank2k_lower_any(A, U, V, n, k);
      mirror(A, n);
  }
}

}  // namespace fusionmap::fusion::simd

#else  // Built without AVX2: never called, since cpu_has_avx2_fma() is then false.

namespace fusionmap::fusion::simd {
bool pattern_columns_avx2(patterns::PatternId, const double*, int, const double*, double*) { return false; }
bool gain_update_avx2(const double*, const double*, const double*, const double*, const double*, int, int, double*,
                      double*, double*, double*) {
  return false;
}
void joseph_update_avx2(double*, const double*, const double*, const double*, int, int) {}
void symmetric_rank2k_update_avx2(double*, const double*, const double*, int, int) {}
}  // namespace fusionmap::fusion::simd

#endif
