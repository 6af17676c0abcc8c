#pragma once
// Small dense helpers for the filter's inner loop: fixed sizes, no heap, no BLAS-style paths.
#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace fusionmap::fusion {

/// Copies the strict lower triangle of the square matrix A onto its upper triangle.
template <class Derived>
void mirror_lower(Eigen::MatrixBase<Derived>& A) {
  for (Eigen::Index c = 1; c < A.cols(); ++c) {
    for (Eigen::Index r = 0; r < c; ++r) A(r, c) = A(c, r);
  }
}

/// A <- A - (U V^T + V U^T) for a symmetric N x N matrix A: a symmetric rank-2k update. Only the
/// lower triangle is computed, then mirrored, so A stays exactly symmetric and the work is about
/// half of a full product. U and V are N x k (k <= kMaxK); with a compile-time k the inner sum
/// unrolls and the compiler vectorises along the column.
template <int N, int K, int kMaxK>
void symmetric_rank2k_update(Eigen::Matrix<double, N, N>& A, const Eigen::Matrix<double, N, K, 0, N, kMaxK>& U,
                             const Eigen::Matrix<double, N, K, 0, N, kMaxK>& V) {
  const int k_count = static_cast<int>(U.cols());
  const double* u = U.data();
  const double* v = V.data();
  for (int c = 0; c < N; ++c) {
    double uc[kMaxK], vc[kMaxK];
    for (int k = 0; k < k_count; ++k) {
      uc[k] = u[k * N + c];
      vc[k] = v[k * N + c];
    }
    double* a = A.data() + c * N;
    for (int r = c; r < N; ++r) {
      double sum = 0.0;
      if constexpr (K != Eigen::Dynamic) {
        for (int k = 0; k < K; ++k) sum += u[k * N + r] * vc[k] + v[k * N + r] * uc[k];
      } else {
        for (int k = 0; k < k_count; ++k) sum += u[k * N + r] * vc[k] + v[k * N + r] * uc[k];
      }
      a[r] -= sum;
    }
  }
  mirror_lower(A);
}

/// Inverse of a small symmetric positive definite matrix through its Cholesky factor,
/// S^-1 = L^-T L^-1, with L^-1 by forward substitution. Returns false (and leaves S_inv
/// unspecified) when S is not positive definite. Eigen's LLT::solve with a matrix right-hand
/// side takes its blocked triangular-solve path, which costs more than the rest of a small
/// correction.
template <class MatM>
bool invert_spd(const MatM& S, MatM& S_inv) {
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const MatM& L = llt.matrixLLT();  // Lower triangle holds L.
  const Eigen::Index m = S.rows();
  MatM Li = MatM::Zero(m, m);
  for (Eigen::Index j = 0; j < m; ++j) {
    Li(j, j) = 1.0 / L(j, j);
    for (Eigen::Index i = j + 1; i < m; ++i) {
      double sum = 0.0;
      for (Eigen::Index k = j; k < i; ++k) sum += L(i, k) * Li(k, j);
      Li(i, j) = -sum / L(i, i);
    }
  }
  // S^-1 = Li^T Li; Li is lower triangular, so entry (r, c) sums over k >= max(r, c).
  S_inv.resize(m, m);
  for (Eigen::Index c = 0; c < m; ++c) {
    for (Eigen::Index r = c; r < m; ++r) {
      double sum = 0.0;
      for (Eigen::Index k = r; k < m; ++k) sum += Li(k, r) * Li(k, c);
      S_inv(r, c) = S_inv(c, r) = sum;
    }
  }
  return true;
}

}  // namespace fusionmap::fusion
