#include "vo/gyro_prior.hpp"

#include <algorithm>

namespace fusionmap {

namespace {
Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}
}  // namespace

GyroPrior::GyroPrior(const std::vector<ImuSample>& imu, const Eigen::Matrix3d& R_camera_imu, double bias_rest_s)
    : R_camera_imu_(R_camera_imu) {
  for (const ImuSample& s : imu) {
    if (s.kind != ImuKind::kGyro || !s.v.allFinite()) continue;
    if (!t_.empty() && s.t <= t_.back()) continue;
    t_.push_back(s.t);
    w_.push_back(s.v);
  }
  if (t_.empty() || bias_rest_s <= 0) return;
  int n = 0;
  for (std::size_t i = 0; i < t_.size() && t_[i] <= t_.front() + bias_rest_s; ++i, ++n) bias_ += w_[i];
  bias_ /= std::max(1, n);
  for (auto& w : w_) w -= bias_;
}

bool GyroPrior::rotation(double t0, double t1, Eigen::Matrix3d& R) const {
  R.setIdentity();
  if (t_.empty() || t0 < t_.front() || t1 > t_.back() + 0.05 || t1 < t0) return false;
  // Sample i holds from t_[i] to t_[i + 1].
  auto it = std::upper_bound(t_.begin(), t_.end(), t0);
  std::size_t i = static_cast<std::size_t>(it - t_.begin()) - 1;
  double t = t0;
  Eigen::Matrix3d R_imu = Eigen::Matrix3d::Identity();
  while (t < t1) {
    const double end = (i + 1 < t_.size()) ? std::min(t1, t_[i + 1]) : t1;
    R_imu = R_imu * exp_so3(w_[i] * (end - t));
    t = end;
    if (i + 1 < t_.size()) ++i;
  }
  R = R_camera_imu_ * R_imu * R_camera_imu_.transpose();
  return true;
}

}  // namespace fusionmap
