#pragma once
// The Joseph-form covariance update, (I - KH) P (I - KH)^T + K R K^T, for any gain K, with
// G = P H^T, S0 = H P H^T (no R), S = S0 + R and R = L L^T (L lower triangular):
//   one step:  P - K G^T - G K^T + K S K^T  = P - (K D^T + D K^T),  D = G - K S / 2;
//   two steps: P - K G^T - G K^T + K S0 K^T = P - (K E^T + E K^T),  E = G - K S0 / 2,
//              then + K R K^T                = + U U^T,              U = K L.
// All are exact algebra, for every K: nothing assumes K = G S^-1. They differ in floating point.
// In the one-step form R reaches P only through S, which rounds R's share at eps * S0 / R
// relative: once S0 / R passes about 1e16 R is gone, and a precise measurement of a poorly known
// state leaves a zero or negative variance
// (EkfJoseph.KeepsTheMeasurementVarianceUnderExtremeConditioning). The two-step form adds R last,
// after the large terms have cancelled, at 1.5x the one-step's cost. So the update takes one step
// while every S0(i, i) <= kOneStepRatio R(i, i) (R's share then rounded at most 2e-8 relative),
// and two otherwise.
//
// P stays exactly symmetric: the portable kernel computes the lower triangle and mirrors it; the
// AVX2 one sums entries (r, c) and (c, r) from the same products in the same order. O(N^2 m).
#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cmath>

#include "fusion/simd_kernels.hpp"
#include "fusion/small_linalg.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

/// S0 / R above which the R term goes in as a second step.
inline constexpr double kOneStepRatio = 1e8;

/// Whether the one-step form keeps R to 2e-8 relative: every S0(i, i) <= kOneStepRatio R(i, i).
template <class MatM>
bool one_step_is_exact_enough(const MatM& S0, const MatM& R) {
  for (Eigen::Index i = 0; i < R.rows(); ++i)
    if (!(S0(i, i) <= kOneStepRatio * R(i, i))) return false;
  return true;
}

/// P <- P - (K E^T + E K^T), then, with `two_steps`, + U U^T: from the factors, in this order.
/// Uses the AVX2 kernel for N = 15 when it is enabled.
template <int N, int M, int kMax, class Factor>
void joseph_apply(Mat<N>& P, const Factor& K, const Factor& E, const Factor& U, bool two_steps) {
  const int m = static_cast<int>(K.cols());
  if (N >= 15 && simd::simd_enabled()) {
    if (two_steps) {
      simd::joseph_update_avx2(P.data(), K.data(), E.data(), U.data(), N, m);
    } else {
      simd::symmetric_rank2k_update_avx2(P.data(), K.data(), E.data(), N, m);
    }
  } else {
    symmetric_rank2k_update<N, M, kMax>(P, K, E);
    if (!two_steps) return;
    const Factor minus_half_U = -0.5 * U;  // P - (U (-U/2)^T + (-U/2) U^T) = P + U U^T.
    symmetric_rank2k_update<N, M, kMax>(P, U, minus_half_U);
  }
}

/// R's lower Cholesky factor; the square roots of the diagonal when R is diagonal. R has been
/// checked symmetric positive definite.
template <class MatM>
MatM cholesky_factor(const MatM& R) {
  MatM L = MatM::Zero(R.rows(), R.cols());
  if (R.isDiagonal(0.0)) {
    for (Eigen::Index i = 0; i < R.rows(); ++i) L(i, i) = std::sqrt(R(i, i));
    return L;
  }
  return Eigen::LLT<MatM>(R).matrixL();
}

/// P <- (I - KH) P (I - KH)^T + K R K^T, with G = P H^T and S0 = H P H^T, for any gain K.
/// `two_steps` forces the two-step form; otherwise it is taken when S0 / R needs it.
template <int N, int M, int kMax, class MatNM, class MatM>
void joseph_update(Mat<N>& P, const MatNM& K, const MatNM& G, const MatM& S0, const MatM& R, bool two_steps = false) {
  using Factor = Eigen::Matrix<double, N, M, 0, N, kMax>;
  two_steps = two_steps || !one_step_is_exact_enough(S0, R);
  const Factor Kf = K;
  const Factor E = G - 0.5 * K * (two_steps ? S0 : MatM(S0 + R));
  const Factor U = two_steps ? Factor(K * cholesky_factor(R)) : Factor(Factor::Zero(K.rows(), K.cols()));
  joseph_apply<N, M, kMax>(P, Kf, E, U, two_steps);
}

}  // namespace fusionmap::fusion
