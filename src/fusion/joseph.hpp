#pragma once
// The Joseph-form covariance update, (I - KH) P (I - KH)^T + K R K^T, for any gain K, in two
// symmetric rank-2m steps with G = P H^T and S0 = H P H^T (no R):
//   (I - KH) P (I - KH)^T = P - K G^T - G K^T + K S0 K^T = P - (K E^T + E K^T),  E = G - K S0 / 2;
//   + K R K^T                                             = P - (K V^T + V K^T),  V = -K R / 2.
// Both identities are exact algebra, for every K: nothing assumes K = G S^-1. The order matters
// in floating point. R is added last, after the cancellation of the large terms, so a precise
// measurement of a poorly known state keeps R's variance. Folding R into the first step (with
// S = S0 + R) is the same algebra, but S rounds R away once S0 / R passes about 1e16, and the
// variance comes out zero or negative (EkfJoseph.KeepsTheMeasurementVarianceUnderExtremeConditioning).
//
// P stays exactly symmetric: the portable kernel computes the lower triangle and mirrors it; the
// AVX2 one sums entries (r, c) and (c, r) from the same products in the same order. O(N^2 m).
#include <Eigen/Core>

#include "fusion/simd_kernels.hpp"
#include "fusion/small_linalg.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

/// P <- (I - KH) P (I - KH)^T + K R K^T, with G = P H^T and S0 = H P H^T. Uses the AVX2 kernels
/// for N = 15 when they are enabled.
template <int N, int M, int kMax, class MatNM, class MatM>
void joseph_update(Mat<N>& P, const MatNM& K, const MatNM& G, const MatM& S0, const MatM& R) {
  using Factor = Eigen::Matrix<double, N, M, 0, N, kMax>;
  const Factor Kf = K;
  const Factor E = G - 0.5 * K * S0;
  const Factor V = -0.5 * K * R;
  const int m = static_cast<int>(K.cols());
  if (N >= 15 && simd::simd_enabled()) {
    simd::symmetric_rank2k_update_avx2(P.data(), Kf.data(), E.data(), N, m);
    simd::symmetric_rank2k_update_avx2(P.data(), Kf.data(), V.data(), N, m);
  } else {
    symmetric_rank2k_update<N, M, kMax>(P, Kf, E);
    symmetric_rank2k_update<N, M, kMax>(P, Kf, V);
  }
}

}  // namespace fusionmap::fusion
