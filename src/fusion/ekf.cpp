#include "fusion/ekf.hpp"

#include <Eigen/Cholesky>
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
  const Vec<N> x0 = x_;
  const Mat<N> P0 = P_;
  Model::predict(x_, dt, &F);
  P_ = F * P_ * F.transpose() + Q_ * dt;
  P_ = 0.5 * (P_ + P_.transpose());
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

  // With HP = H P: S = HP H^T + R, K = (HP)^T S^-1 (P symmetric).
  const Eigen::Matrix<double, Eigen::Dynamic, N, 0, kMaxMeasDim, N> HP = H * P_;
  const MeasMat S = HP * H.transpose() + m.R;
  const Eigen::LDLT<MeasMat> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) {
    res.reason = Rejection::kSingular;
    return res;
  }
  res.nis = y.dot(ldlt.solve(y));
  res.mahalanobis = std::sqrt(std::max(res.nis, 0.0));
  if (res.mahalanobis > threshold_sigmas) {
    res.reason = Rejection::kGate;
    return res;
  }
  const Eigen::Matrix<double, N, Eigen::Dynamic, 0, N, kMaxMeasDim> K = ldlt.solve(HP).transpose();
  x_ += K * y;
  for (int a : State::kAngles) x_[a] = wrap_angle(x_[a]);
  // Joseph form, (I - KH) P (I - KH)^T + K R K^T, expanded so that it costs O(N^2 m):
  // B = (I - KH) P = P - K HP;  P+ = B - (B H^T) K^T + K R K^T.
  const Mat<N> B = P_ - K * HP;
  P_ = B - (B * H.transpose()) * K.transpose() + K * m.R * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose());
  res.accepted = true;
  return res;
}

template class Ekf<PlanarMotionModel>;
template class Ekf<Full3DMotionModel>;

}  // namespace fusionmap::fusion
