#pragma once
// A same-run reference for the 3D filter: the work robot_localization's EKF core does per message
// (noetic's Ekf::predict and Ekf::correct, with FilterBase's time step, angle wrapping and
// Mahalanobis check), with dynamic-size Eigen matrices. Its model is written here from that
// package's equations and uses nothing of src/fusion's motion model, so that the test
// (tests/fusion/test_rl_reference.cpp) would see our filter depart from robot_localization's:
//  - the transfer function A: position += R(rpy) (v dt + a dt^2 / 2) with R = Rz(yaw) Ry(pitch)
//    Rx(roll) body-to-world, rpy += E(roll, pitch) w dt (Euler rates from body rates),
//    v += a dt, a constant; the state is stepped as x = A(x) x and its angles clamped to [-pi, pi];
//  - its Jacobian J = A plus the derivatives of those rotations by roll, pitch and yaw (the dF*_dR,
//    dF*_dP, dF*_dY terms), as noetic has them since robot_localization PR #592 (2020), which
//    fixed the sign of d(yaw)/d(pitch); before that release this reference would not be rl's;
//  - P = J P J^T + Q dt: the process noise is scaled by dt, not passed through J;
//  - the correction: innovation angles wrapped by whole turns, the squared Mahalanobis distance
//    rejected when >= threshold^2, the state update and the dense Joseph form, then the angles
//    clamped again.
// Two levels, for the benchmark:
//  - kArithmetic: the dense linear algebra, with the state stepped by the kinematic equations
//    themselves instead of the product A x, and the correction's subsets gathered straight from
//    our measurement's index list. A lower bound on the core's cost.
//  - kFullCore: also what the core does around that arithmetic: x = A x, and a correction that
//    builds the updated indices from a 15-entry update vector (skipping NaN and inf values),
//    zero-initialises the subsets and copies them out of a full 15-vector measurement and its
//    15 x 15 covariance, taking |variance| and raising variances below 1e-9 to 1e-9. (Our
//    Ekf::correct rejects a non-positive variance instead; our bag input repairs it first, as rl.)
// Left out: the control term, the dynamic process noise, and processMeasurement's first-message
// initialisation (both filters here start from the same x and P).
#include <Eigen/Core>
#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "core/rng.hpp"
#include "fusion/measurement.hpp"

namespace fusionmap::fusion::bench {

/// robot_localization's kinematic model, in its state order (x y z roll pitch yaw vx vy vz vroll
/// vpitch vyaw ax ay az).
namespace rl_model {

using S = Full3DState;

/// rl's PI and TAU (filter_common.h).
inline constexpr double kPi = 3.141592653589793;
inline constexpr double kTau = 6.283185307179587;

/// FilterUtilities::clampRotation: whole turns off until the angle is in [-pi, pi].
inline double clamp_rotation(double a) {
  while (a > kPi) a -= kTau;
  while (a < -kPi) a += kTau;
  return a;
}

/// The trigonometry of one orientation, and the matrices the transfer function is made of.
struct Attitude {
  double sr, cr, sp, cp, sy, cy, cpi, tp;  // sin, cos of roll, pitch, yaw; 1 / cos and tan of pitch.
  explicit Attitude(const Eigen::VectorXd& x)
      : sr(std::sin(x(S::kRoll))), cr(std::cos(x(S::kRoll))),
        sp(std::sin(x(S::kPitch))), cp(std::cos(x(S::kPitch))),
        sy(std::sin(x(S::kYaw))), cy(std::cos(x(S::kYaw))), cpi(1.0 / cp), tp(sp * cpi) {}

  /// Body to world, Rz(yaw) Ry(pitch) Rx(roll).
  Eigen::Matrix3d rotation() const {
    Eigen::Matrix3d R;
    R << cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
         sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
         -sp,     cp * sr,                cp * cr;
    return R;
  }
  /// Its derivatives by roll, pitch and yaw, entry by entry.
  Eigen::Matrix3d rotation_by_roll() const {
    Eigen::Matrix3d D;
    D << 0.0, cy * sp * cr + sy * sr, -cy * sp * sr + sy * cr,
         0.0, sy * sp * cr - cy * sr, -sy * sp * sr - cy * cr,
         0.0, cp * cr,                -cp * sr;
    return D;
  }
  Eigen::Matrix3d rotation_by_pitch() const {
    Eigen::Matrix3d D;
    D << -cy * sp, cy * cp * sr, cy * cp * cr,
         -sy * sp, sy * cp * sr, sy * cp * cr,
         -cp,      -sp * sr,     -sp * cr;
    return D;
  }
  Eigen::Matrix3d rotation_by_yaw() const {
    Eigen::Matrix3d D;
    D << -sy * cp, -sy * sp * sr - cy * cr, -sy * sp * cr + cy * sr,
         cy * cp,  cy * sp * sr - sy * cr,  cy * sp * cr + sy * sr,
         0.0,      0.0,                     0.0;
    return D;
  }
  /// Euler-angle rates from body rates: rpy_dot = E w (its first column is e_x).
  Eigen::Matrix3d euler_rates() const {
    Eigen::Matrix3d E;
    E << 1.0, sr * tp,  cr * tp,
         0.0, cr,       -sr,
         0.0, sr * cpi, cr * cpi;
    return E;
  }
};

/// A, the transfer function for dt: identity plus the rotation and Euler-rate blocks. Writes only
/// the entries that depend on the state or dt, as rl does (the rest stay the identity's).
inline void transfer_function(const Attitude& att, double dt, Eigen::MatrixXd& A) {
  const Eigen::Matrix3d R = att.rotation();
  A.block<3, 3>(S::kX, S::kVx) = R * dt;
  A.block<3, 3>(S::kX, S::kAx) = R * (0.5 * dt * dt);
  A.block<3, 3>(S::kRoll, S::kVroll) = att.euler_rates() * dt;
  for (int i = 0; i < 3; ++i) A(S::kVx + i, S::kAx + i) = dt;
}

/// J = A plus the derivatives of A(x) x by the angles (A must be transfer_function's for x, dt).
inline void transfer_function_jacobian(const Attitude& att, const Eigen::VectorXd& x, double dt,
                                       const Eigen::MatrixXd& A, Eigen::MatrixXd& J) {
  J = A;
  // Position rows: d/d(angle) of R (v dt + a dt^2 / 2), velocity and acceleration parts summed.
  const Eigen::Vector3d v = x.segment<3>(S::kVx), a = x.segment<3>(S::kAx);
  const double half_dt2 = 0.5 * dt * dt;
  const Eigen::Matrix3d by_angle[3] = {att.rotation_by_roll(), att.rotation_by_pitch(), att.rotation_by_yaw()};
  for (int c = 0; c < 3; ++c)
    J.block<3, 1>(S::kX, S::kRoll + c) = by_angle[c] * v * dt + by_angle[c] * a * half_dt2;
  // Orientation rows: E w dt depends on roll and pitch through q = sr vpitch + cr vyaw (roll's
  // rate is vroll + q tp, yaw's q / cp) and pitch's rate cr vpitch - sr vyaw, which is dq/droll.
  const double vp = x(S::kVpitch), vy = x(S::kVyaw);
  const double q = att.sr * vp + att.cr * vy, dq_droll = att.cr * vp - att.sr * vy;
  J(S::kRoll, S::kRoll) = 1.0 + dq_droll * att.tp * dt;
  J(S::kRoll, S::kPitch) = q * att.cpi * att.cpi * dt;  // d tan / d pitch = 1 / cos^2.
  J(S::kPitch, S::kRoll) = -q * dt;
  J(S::kYaw, S::kRoll) = dq_droll * att.cpi * dt;
  J(S::kYaw, S::kPitch) = q * att.tp * att.cpi * dt;  // d (1 / cos) / d pitch = tan / cos.
}

/// The same step as x = A x, written as the kinematic equations (no dense product).
inline void step_state(const Attitude& att, double dt, Eigen::VectorXd& x) {
  const Eigen::Vector3d v = x.segment<3>(S::kVx), w = x.segment<3>(S::kVroll), a = x.segment<3>(S::kAx);
  x.segment<3>(S::kX) += att.rotation() * (v * dt + a * (0.5 * dt * dt));
  x.segment<3>(S::kRoll) += att.euler_rates() * w * dt;
  x.segment<3>(S::kVx) += a * dt;
}

inline void wrap_state_angles(Eigen::VectorXd& x) {
  for (int i : {S::kRoll, S::kPitch, S::kYaw}) x(i) = clamp_rotation(x(i));
}

}  // namespace rl_model

/// What a stream's measurements are centred on (each value gets N(0, 0.01) noise on top).
struct StreamMotion {
  double roll = 0.0, pitch = 0.0;  ///< Held constant, rad.
  double yaw_rate = 0.0;           ///< World yaw rate, rad/s; yaw starts at 0 and wraps at +-pi.
  double vx = 0.5;                 ///< Forward speed, m/s.
};

/// robot_localization-like 3D inputs, 10 s per 2000 measurements: every 20 ms an IMU message,
/// split as rl splits it into orientation, angular velocity and linear acceleration (3 variables
/// each) that all carry the message's stamp, and 10 ms later a 4-variable wheel twist. So only
/// the first part of a message predicts; the other two only correct, as in rl. The body rates and
/// accelerations are those of `motion` (constant roll and pitch, turning at yaw_rate at speed vx).
inline std::vector<Measurement> full3d_stream(int count, const StreamMotion& motion = {}) {
  using S = Full3DState;
  const double sr = std::sin(motion.roll), cr = std::cos(motion.roll);
  const double sp = std::sin(motion.pitch), cp = std::cos(motion.pitch);
  // Body rates of a turn at yaw_rate with roll and pitch held: w = E^-1 (0, 0, yaw_rate).
  const Eigen::Vector3d w(-sp * motion.yaw_rate, sr * cp * motion.yaw_rate, cr * cp * motion.yaw_rate);
  const Eigen::Vector3d a(0.0, w.z() * motion.vx, -w.y() * motion.vx);  // Centripetal, w x v, in the body.
  Rng rng(1);
  std::vector<Measurement> ms;
  for (int k = 0; k < count; ++k) {
    const int message = k / 4, part = k % 4;
    Measurement m;
    m.kind = MeasKind::kDirect;
    m.seq = static_cast<uint64_t>(message);
    if (part != 3) {  // IMU parts (sensor 0, channels 0-2): roll pitch yaw, or their rates, or accelerations.
      m.t = m.t_arrival = 0.02 * message;
      m.channel = part;
      const int first[3] = {S::kRoll, S::kVroll, S::kAx};
      const double yaw = std::remainder(motion.yaw_rate * m.t, rl_model::kTau);
      const Eigen::Vector3d mean[3] = {{motion.roll, motion.pitch, yaw}, w, a};
      m.z.resize(3);
      for (int i = 0; i < 3; ++i) {
        m.z[i] = mean[part][i] + rng.normal(0.0, 0.01);
        m.index[i] = first[part] + i;
      }
      m.R = MeasMat::Identity(3, 3) * 1e-3;
    } else {  // Wheel odometry twist (sensor 1): vx vy vz vyaw.
      m.t = m.t_arrival = 0.02 * message + 0.01;
      m.sensor = 1;
      const int idx[4] = {S::kVx, S::kVy, S::kVz, S::kVyaw};
      const double mean[4] = {motion.vx, 0.0, 0.0, w.z()};
      m.z.resize(4);
      for (int i = 0; i < 4; ++i) {
        m.z[i] = mean[i] + rng.normal(0.0, 0.01);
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

  /// rl predicts only forward in time: a measurement at the last one's stamp (the later parts of
  /// an IMU message) is only corrected.
  void predict_to(double t) {
    double dt = t - t_;
    if (!(dt > 0)) return;
    if (dt > 100000.0) dt = 0.01;  // FilterBase::validateDelta, for bags played with sim time.
    const rl_model::Attitude att(x_);
    rl_model::transfer_function(att, dt, A_);
    rl_model::transfer_function_jacobian(att, x_, dt, A_, J_);
    if (level_ == Level::kFullCore) {
      x_ = A_ * x_;
    } else {
      rl_model::step_state(att, dt, x_);
    }
    rl_model::wrap_state_angles(x_);
    P_ = J_ * P_ * J_.transpose();
    P_.noalias() += dt * Q_;
    t_ = t;
  }

  /// kArithmetic: our measurement, with the subsets gathered straight from its index list.
  /// Returns whether the Mahalanobis check accepted it (threshold in sigmas).
  bool correct(const Measurement& m, double threshold_sigmas = kNoGate) {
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
    return apply(z, hx, R, H, idx, n, threshold_sigmas);
  }

  /// kFullCore: the subsets built as robot_localization's correct builds them.
  bool correct(const FullSizeMeasurement& m, double threshold_sigmas = kNoGate) {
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
    return apply(z, hx, R, H, idx.data(), n, threshold_sigmas);
  }

  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::MatrixXd& P() const { return P_; }

 private:
  /// The dense arithmetic both levels share: gain, wrapped innovation, the Mahalanobis check (rl
  /// computes it even when no threshold is set), state update and the dense Joseph form.
  bool apply(const Eigen::VectorXd& z, const Eigen::VectorXd& hx, const Eigen::MatrixXd& R,
             const Eigen::MatrixXd& H, const int* idx, int n, double threshold_sigmas) {
    const Eigen::MatrixXd PHt = P_ * H.transpose();
    const Eigen::MatrixXd S_inv = (H * PHt + R).inverse();
    const Eigen::MatrixXd K = PHt * S_inv;
    Eigen::VectorXd y = z - hx;
    for (int i = 0; i < n; ++i) {
      if (idx[i] < Full3DState::kRoll || idx[i] > Full3DState::kYaw) continue;
      while (y(i) < -rl_model::kPi) y(i) += rl_model::kTau;
      while (y(i) > rl_model::kPi) y(i) -= rl_model::kTau;
    }
    if (y.dot(S_inv * y) >= threshold_sigmas * threshold_sigmas) return false;
    x_.noalias() += K * y;
    Eigen::MatrixXd gain_residual = I_;
    gain_residual.noalias() -= K * H;
    P_ = gain_residual * P_ * gain_residual.transpose();
    P_.noalias() += K * R * K.transpose();
    rl_model::wrap_state_angles(x_);
    return true;
  }

  Level level_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_, Q_, I_, A_, J_;
  double t_ = 0.0;
};

}  // namespace fusionmap::fusion::bench
