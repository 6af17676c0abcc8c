#include "fusion/ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "core/angles.hpp"
#include "fusion/measurement_models.hpp"

namespace fusionmap::fusion {

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kGate: return "mahalanobis_gate";
    case Rejection::kNotFinite: return "not_finite";
    case Rejection::kBadCovariance: return "bad_covariance";
    case Rejection::kModel: return "model_mismatch";
    case Rejection::kSingular: return "singular_innovation";
  }
  return "?";
}

template <class Model>
void Ekf<Model>::reset(const Vec<N>& x, const Mat<N>& P, double t) {
  x_ = x;
  P_ = P;
  t_ = t;
}

template <class Model>
void Ekf<Model>::predict_to(double t) {
  const double dt = t - t_;
  if (!(dt > 0.0)) return;
  Mat<N> F;
  Vec<N> x0;
  Mat<N> P0;
  if (record_) {
    x0 = x_;
    P0 = P_;
  }
  Model::predict(x_, dt, &F);
  // F = I + A with A sparse (non-zero only at Model::kJacobianPattern). U = P F^T = P + P A^T, then
  // F P F^T = F U = (U^T + U^T A^T)^T, which is symmetric, so its transpose is itself: both steps
  // are column operations on contiguous memory over A's few entries.
  Mat<N> U = P_;
  for (const auto& [i, j] : Model::kJacobianPattern) U.col(i) += (F(i, j) - (i == j ? 1.0 : 0.0)) * P_.col(j);
  const Mat<N> V = U.transpose();
  P_ = V;
  for (const auto& [i, j] : Model::kJacobianPattern) P_.col(i) += (F(i, j) - (i == j ? 1.0 : 0.0)) * V.col(j);
  if (q_diagonal_) {
    P_.diagonal() += Q_.diagonal() * dt;
  } else {
    P_ += Q_ * dt;
  }
  if (record_) record_->push_back({t_, t, x0, P0, F, x_, P_});
  t_ = t;
}

template <class Model>
CorrectResult Ekf<Model>::correct(const Measurement& m, double threshold_sigmas) {
  CorrectResult res;
  const int dim = static_cast<int>(m.z.size());
  res.dim = dim;
  if (!m.z.allFinite() || !m.R.allFinite()) {
    res.reason = Rejection::kNotFinite;
    return res;
  }
  for (int i = 0; i < dim; ++i) {
    if (!(m.R(i, i) > 0.0)) {
      res.reason = Rejection::kBadCovariance;
      return res;
    }
  }
  MeasVec z_pred;
  MeasJac<N> H;
  std::array<bool, kMaxMeasDim> angle;
  if (!linearize<State>(m, x_, z_pred, H, angle)) {
    res.reason = Rejection::kModel;
    return res;
  }
  MeasVec y = m.z - z_pred;
  for (int i = 0; i < dim; ++i)
    if (angle[i]) y[i] = wrap_angle(y[i]);
  const bool selector = m.kind == MeasKind::kDirect;
  switch (dim) {
    case 1: return update<1>(m, y, H, selector, threshold_sigmas, res);
    case 2: return update<2>(m, y, H, selector, threshold_sigmas, res);
    case 3: return update<3>(m, y, H, selector, threshold_sigmas, res);
    case 4: return update<4>(m, y, H, selector, threshold_sigmas, res);
    case 6: return update<6>(m, y, H, selector, threshold_sigmas, res);
    default: return update<Eigen::Dynamic>(m, y, H, selector, threshold_sigmas, res);
  }
}

template <class Model>
template <int M>
CorrectResult Ekf<Model>::update(const Measurement& m, const MeasVec& y_in, const MeasJac<N>& H_in, bool selector,
                                 double threshold_sigmas, CorrectResult res) {
  constexpr int kMax = M == Eigen::Dynamic ? kMaxMeasDim : M;
  using VecM = Eigen::Matrix<double, M, 1, 0, kMax, 1>;
  using MatM = Eigen::Matrix<double, M, M, 0, kMax, kMax>;
  using MatMN = Eigen::Matrix<double, M, N, M == 1 ? Eigen::RowMajor : Eigen::ColMajor, kMax, N>;
  using MatNM = Eigen::Matrix<double, N, M, 0, N, kMax>;
  const int dim = static_cast<int>(y_in.size());
  const VecM y = y_in;
  const MatM R = m.R;
  const MatMN H = H_in;
  // HP = H P (a gather of rows for direct measurements). S = HP H^T + R, K = (HP)^T S^-1.
  MatMN HP(dim, N);
  if (selector) {
    for (int i = 0; i < dim; ++i) HP.row(i) = P_.row(m.index[i]);
  } else {
    HP.noalias() = H.lazyProduct(P_);
  }
  MatM S(dim, dim);
  if (selector) {
    for (int j = 0; j < dim; ++j) S.col(j) = HP.col(m.index[j]);
  } else {
    S.noalias() = HP.lazyProduct(H.transpose());
  }
  S += R;
  const Eigen::LLT<MatM> llt(S);
  if (llt.info() != Eigen::Success) {
    res.reason = Rejection::kSingular;
    return res;
  }
  // S is at most 6 x 6 and positive definite: its inverse is cheap and keeps the gain a product.
  const MatM S_inv = llt.solve(MatM::Identity(dim, dim));
  res.nis = y.dot(S_inv.lazyProduct(y));
  res.mahalanobis = std::sqrt(std::max(res.nis, 0.0));
  if (res.mahalanobis > threshold_sigmas) {
    res.reason = Rejection::kGate;
    return res;
  }
  const MatNM K = HP.transpose().lazyProduct(S_inv);
  x_.noalias() += K.lazyProduct(y);
  for (int a : State::kAngles) x_[a] = wrap_angle(x_[a]);
  // Joseph form, (I - KH) P (I - KH)^T + K R K^T, expanded so that it costs O(N^2 m). The
  // products are small and fixed-size: lazyProduct keeps Eigen from its large-matrix (GEMM) path.
  // B = (I - KH) P = P - K HP;  P+ = B - (B H^T) K^T + K R K^T = B - (B H^T - K R) K^T.
  Mat<N> B = P_;
  B.noalias() -= K.lazyProduct(HP);
  MatNM BHt(N, dim);
  if (selector) {
    for (int j = 0; j < dim; ++j) BHt.col(j) = B.col(m.index[j]);
  } else {
    BHt.noalias() = B.lazyProduct(H.transpose());
  }
  BHt.noalias() -= K.lazyProduct(R);
  P_ = B;
  P_.noalias() -= BHt.lazyProduct(K.transpose());
  symmetrize(P_);
  res.accepted = true;
  return res;
}

template class Ekf<PlanarMotionModel>;
template class Ekf<Full3DMotionModel>;

}  // namespace fusionmap::fusion
