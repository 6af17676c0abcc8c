#pragma once
// AVX2 + FMA builds of the filter's inner kernels (covariance propagation, gain step, the Joseph update's
// rank-2m steps),
// chosen at run time when the CPU has them (the rest of the build targets baseline x86-64). They
// work on raw column-major arrays with at most 16 rows, four rows per instruction, the last group
// masked. simd_kernels.cpp is the only file compiled with -mavx2 -mfma, and it uses no Eigen or
// other inline library code, so no AVX2 instruction can leak into code that runs on a CPU
// without it.
//
// They round differently from the portable kernels (a fused multiply-add rounds once), so results
// agree to about 1e-15 relative, not bit for bit. set_simd_enabled(false) forces the portable path.

#include "fusion/jacobian_patterns.hpp"

namespace fusionmap::fusion::simd {

/// True when the CPU has AVX2 and FMA and the library was built for x86-64.
bool cpu_has_avx2_fma();
/// Whether the filter uses these kernels: the CPU's capability, unless set_simd_enabled(false).
bool simd_enabled();
/// Turns the AVX2 kernels on (only if the CPU has them) or off, for tests and benchmarks.
void set_simd_enabled(bool on);

/// For one of the motion models' Jacobian patterns (fusion/jacobian_patterns.hpp):
/// out.col(i) = in.col(i) + sum over the pattern's entries e in row i of coef[e] * in.col(col[e]),
/// for i < the pattern's moving rows. in and out have `rows` rows (their leading dimension), which
/// must be the pattern's state dimension (first pass of F P F^T) or its moving rows (second pass);
/// returns false otherwise.
bool pattern_columns_avx2(patterns::PatternId pattern, const double* in, int rows, const double* coef, double* out);

/// The correction's gain step for an n-state filter and an m-dimensional measurement, with the
/// Joseph update's factors (fusion/joseph.hpp): K = G S^-1, x += K y, E = G - K Sx / 2 and, when
/// L is not null, U = K L; G n x m (ld n), Sx (S0 = H P H^T, or S for the one-step form), L (R's
/// lower Cholesky factor) and S^-1 m x m (ld m), y an m-vector. Handles n = 15; returns false
/// otherwise.
bool gain_update_avx2(const double* G, const double* Sx, const double* L, const double* S_inv, const double* y, int n,
                      int m, double* K, double* E, double* U, double* x);

/// The Joseph update's two steps in one sweep over A, in their order:
/// A <- (A - (K E^T + E K^T)) + U U^T, for a symmetric n x n A (ld n), K, E, U n x m (ld n).
/// A stays exactly symmetric. n <= 16.
void joseph_update_avx2(double* A, const double* K, const double* E, const double* U, int n, int m);

/// A <- A - (U V^T + V U^T) for a symmetric n x n A (ld n), U and V n x k (ld n). A stays exactly
/// symmetric. n <= 16.
void symmetric_rank2k_update_avx2(double* A, const double* U, const double* V, int n, int k);

}  // namespace fusionmap::fusion::simd
