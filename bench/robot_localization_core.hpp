#pragma once
// A same-run reference for the 3D filter's speed: the work robot_localization's EKF core does per
// predict + correct (its Ekf::predict and Ekf::correct), with dynamic-size Eigen matrices, written
// here from that package's published algorithm. Two levels:
//  - kArithmetic: only the dense linear algebra. Dense J P J^T + Q dt; a correction that inverts
//    H P H^T + R in full and applies the dense Joseph form (I - KH) P (I - KH)^T + K R K^T. The
//    state step and Jacobian are our Full3DMotionModel's. A lower bound on that core's cost.
//  - kFullCore: also what the core itself does around that arithmetic. The predict fills a
//    15 x 15 transfer function A (rotation and Euler-rate blocks times dt) and steps the state as
//    x = A x, with J = A plus the derivative entries. The correct builds the list of updated
//    indices from a 15-entry update vector, skipping NaN values. It then zero-initialises the
//    subsets and copies them out of a full 15-vector measurement and its 15 x 15 covariance.
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "fusion/measurement.hpp"
#include "fusion/motion_model.hpp"

namespace fusionmap::fusion::bench {

/// robot_localization-like 3D inputs at 200 Hz: an IMU message as its three parts (orientation,
/// angular velocity, linear acceleration; 3 variables each) and a 4-variable wheel twist.
inline std::vector<Measurement> full3d_stream(int count) {
  using S = Full3DState;
  Rng rng(1);
  std::vector<Measurement> ms;
  for (int k = 0; k < count; ++k) {
    Measurement m;
    m.t = 0.005 * k;
    m.kind = MeasKind::kDirect;
    if (k % 4 != 3) {  // IMU parts: roll pitch yaw, or their rates, or linear accelerations.
      const int first[3] = {S::kRoll, S::kVroll, S::kAx};
      m.z.resize(3);
      for (int i = 0; i < 3; ++i) {
        m.z[i] = rng.normal(0.0, 0.01);
        m.index[i] = first[k % 4] + i;
      }
      m.R = MeasMat::Identity(3, 3) * 1e-3;
    } else {  // Wheel odometry twist: vx vy vz vyaw.
      const int idx[4] = {S::kVx, S::kVy, S::kVz, S::kVyaw};
      m.z.resize(4);
      for (int i = 0; i < 4; ++i) {
        m.z[i] = (i == 0 ? 0.5 : 0.0) + rng.normal(0.0, 0.01);
        m.index[i] = idx[i];
      }
      m.R = MeasMat::Identity(4, 4) * 1e-3;
    }
    ms.push_back(m);
  }
  return ms;
}

/// A measurement as robot_localization's core receives it: full-size vector and covariance, and
/// which of the 15 variables to fuse.
struct FullSizeMeasurement {
  double t = 0.0;
  Eigen::VectorXd z = Eigen::VectorXd::Zero(15);
  Eigen::MatrixXd R = Eigen::MatrixXd::Zero(15, 15);
  std::vector<int> update_vector = std::vector<int>(15, 0);
};

/// Our measurements in that form (direct measurements only).
inline std::vector<FullSizeMeasurement> to_full_size(const std::vector<Measurement>& ms) {
  std::vector<FullSizeMeasurement> out;
  out.reserve(ms.size());
  for (const Measurement& m : ms) {
    FullSizeMeasurement f;
    f.t = m.t;
    const int n = static_cast<int>(m.z.size());
    for (int i = 0; i < n; ++i) {
      f.z(m.index[i]) = m.z[i];
      f.update_vector[m.index[i]] = 1;
      for (int j = 0; j < n; ++j) f.R(m.index[i], m.index[j]) = m.R(i, j);
    }
    out.push_back(std::move(f));
  }
  return out;
}

class RobotLocalizationCore {
 public:
  enum class Level { kArithmetic, kFullCore };
  explicit RobotLocalizationCore(Level level)
      : level_(level),
        x_(Eigen::VectorXd::Zero(15)),
        P_(Eigen::MatrixXd::Identity(15, 15) * 0.1),
        Q_(Eigen::MatrixXd::Identity(15, 15) * 0.01),
        I_(Eigen::MatrixXd::Identity(15, 15)),
        A_(Eigen::MatrixXd::Identity(15, 15)),
        J_(Eigen::MatrixXd::Identity(15, 15)) {}

  void predict_to(double t) {
    const double dt = t - t_;
    if (!(dt > 0)) return;
    Vec<15> x = x_;
    Mat<15> F;
    Full3DMotionModel::predict(x, dt, &F);
    if (level_ == Level::kFullCore) {
      // A: F without the derivative entries (position by orientation; Euler rates by roll, pitch).
      A_ = F;
      A_.block(0, 3, 3, 3).setZero();
      A_.block(3, 3, 3, 2) = I_.block(3, 3, 3, 2);
      J_ = A_;
      J_.block(0, 3, 3, 3) = F.block<3, 3>(0, 3);
      J_.block(3, 3, 3, 2) = F.block<3, 2>(3, 3);
      x_ = A_ * x_;
      for (int a : {3, 4, 5}) x_(a) = wrap_angle(x_(a));
    } else {
      J_ = F;
      x_ = x;
    }
    P_ = J_ * P_ * J_.transpose();
    P_.noalias() += dt * Q_;
    t_ = t;
  }

  /// kArithmetic: our measurement, with the subsets gathered straight from its index list.
  void correct(const Measurement& m) {
    const int n = static_cast<int>(m.z.size());
    Eigen::VectorXd z(n), hx(n);
    Eigen::MatrixXd R(n, n), H = Eigen::MatrixXd::Zero(n, 15);
    const int* idx = m.index.data();
    for (int i = 0; i < n; ++i) {
      z(i) = m.z[i];
      hx(i) = x_(idx[i]);
      for (int j = 0; j < n; ++j) R(i, j) = m.R(i, j);
      H(i, idx[i]) = 1.0;
    }
    apply(z, hx, R, H, idx, n);
  }

  /// kFullCore: the subsets built as robot_localization's correct builds them.
  void correct(const FullSizeMeasurement& m) {
    std::vector<int> idx;
    for (int i = 0; i < 15; ++i)
      if (m.update_vector[i] && std::isfinite(m.z(i))) idx.push_back(i);
    const int n = static_cast<int>(idx.size());
    Eigen::VectorXd z(n), hx(n);
    Eigen::MatrixXd R(n, n), H(n, 15), gain(15, n);  // The core allocates and zeroes its gain too.
    z.setZero();
    hx.setZero();
    R.setZero();
    H.setZero();
    gain.setZero();
    for (int i = 0; i < n; ++i) {
      z(i) = m.z(idx[i]);
      hx(i) = x_(idx[i]);
      for (int j = 0; j < n; ++j) R(i, j) = m.R(idx[i], idx[j]);
      if (R(i, i) < 0) R(i, i) = std::fabs(R(i, i));
      if (R(i, i) < 1e-9) R(i, i) = 1e-9;
    }
    for (int i = 0; i < n; ++i) H(i, idx[i]) = 1.0;
    apply(z, hx, R, H, idx.data(), n);
  }

  const Eigen::VectorXd& x() const { return x_; }

 private:
  /// The dense arithmetic both levels share: gain, wrapped innovation, the Mahalanobis distance
  /// (robot_localization computes it even when no threshold is set; the full core does too),
  /// state update and the dense Joseph form.
  void apply(const Eigen::VectorXd& z, const Eigen::VectorXd& hx, const Eigen::MatrixXd& R,
             const Eigen::MatrixXd& H, const int* idx, int n) {
    const Eigen::MatrixXd PHt = P_ * H.transpose();
    const Eigen::MatrixXd S_inv = (H * PHt + R).inverse();
    const Eigen::MatrixXd K = PHt * S_inv;
    Eigen::VectorXd y = z - hx;
    for (int i = 0; i < n; ++i)
      if (idx[i] >= 3 && idx[i] <= 5) y(i) = wrap_angle(y(i));
    if (level_ == Level::kFullCore && !(y.dot(S_inv * y) < kNoGate)) return;
    x_.noalias() += K * y;
    Eigen::MatrixXd gain_residual = I_;
    gain_residual.noalias() -= K * H;
    P_ = gain_residual * P_ * gain_residual.transpose();
    P_.noalias() += K * R * K.transpose();
    if (level_ == Level::kFullCore)
      for (int a : {3, 4, 5}) x_(a) = wrap_angle(x_(a));
  }

  Level level_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_, Q_, I_, A_, J_;
  double t_ = 0.0;
};

}  // namespace fusionmap::fusion::bench
