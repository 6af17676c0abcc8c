#pragma once
// Measurement models h(x) with their Jacobians H = dh/dx (paper eq. 3). Defined in the header so
// tests can check each against central differences; instantiated in ekf.cpp.
#include <cmath>

#include "fusion/measurement.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

template <class S>
constexpr bool is_angle(int state_index) {
  for (int a : S::kAngles)
    if (a == state_index) return true;
  return false;
}

/// The number of components a measurement of this kind has (`dim` itself for the direct kinds,
/// which take any number).
constexpr int expected_dim(MeasKind kind, int dim) {
  switch (kind) {
    case MeasKind::kIpsPosition:
    case MeasKind::kAccelXY: return 2;
    case MeasKind::kRange:
    case MeasKind::kGyroZ: return 1;
    default: return dim;
  }
}

/// Predicted measurement and Jacobian at x. `angle[i]` tells which components are angles (their
/// innovation is wrapped). Returns false when the model does not apply to this state layout.
template <class S>
bool linearize(const Measurement& m, const Vec<S::kDim>& x, MeasVec& z_pred, MeasJac<S::kDim>& H,
               std::array<bool, kMaxMeasDim>& angle) {
  constexpr int N = S::kDim;
  const int dim = static_cast<int>(m.z.size());
  if (dim < 1 || dim > kMaxMeasDim || dim != expected_dim(m.kind, dim)) return false;  // Before any indexing.
  z_pred.resize(dim);
  H.setZero(dim, N);
  angle.fill(false);
  switch (m.kind) {
    case MeasKind::kDirect:
    case MeasKind::kWheelTwist:
      for (int i = 0; i < dim; ++i) {
        const int k = m.index[i];
        if (k < 0 || k >= N) return false;
        z_pred[i] = x[k];
        H(i, k) = 1.0;
        angle[i] = is_angle<S>(k);
        if constexpr (S::kWheelSlipIndex >= 0) {
          // In a turn both wheels slip and turn faster than rolling needs, by a fraction that grows
          // with the yaw rate: the encoder speed and yaw rate read (1 + slip |vyaw|) times the true
          // ones. (|vyaw| has a kink at 0; the Jacobian takes the one-sided slope there.)
          if (m.kind == MeasKind::kWheelTwist && (k == S::kVx || k == S::kVyaw)) {
            const double w = x[S::kVyaw], aw = std::abs(w), ks = x[S::kWheelSlipIndex];
            z_pred[i] = (1.0 + ks * aw) * x[k];
            H(i, k) += ks * aw;
            H(i, S::kWheelSlipIndex) = aw * x[k];
            H(i, S::kVyaw) += ks * (w >= 0 ? 1.0 : -1.0) * x[k];
          }
        }
      }
      return true;
    case MeasKind::kIpsPosition: {
      // Roll and pitch are taken as zero for the lever arm (ground robots).
      const double c = std::cos(x[S::kYaw]), s = std::sin(x[S::kYaw]);
      const double lx = m.lever.x(), ly = m.lever.y();
      z_pred[0] = x[S::kX] + c * lx - s * ly;
      z_pred[1] = x[S::kY] + s * lx + c * ly;
      H(0, S::kX) = 1.0;
      H(1, S::kY) = 1.0;
      H(0, S::kYaw) = -s * lx - c * ly;
      H(1, S::kYaw) = c * lx - s * ly;
      return true;
    }
    case MeasKind::kRange: {
      const double c = std::cos(x[S::kYaw]), s = std::sin(x[S::kYaw]);
      const double lx = m.lever.x(), ly = m.lever.y();
      double z_base = 0.0;
      if constexpr (requires { S::kZ; }) z_base = x[S::kZ];
      const Eigen::Vector3d p(x[S::kX] + c * lx - s * ly, x[S::kY] + s * lx + c * ly, z_base + m.lever.z());
      const Eigen::Vector3d d = p - m.anchor;
      const double r = std::max(d.norm(), 1e-9);
      const Eigen::Vector3d u = d / r;
      z_pred[0] = r;
      H(0, S::kX) = u.x();
      H(0, S::kY) = u.y();
      if constexpr (requires { S::kZ; }) H(0, S::kZ) = u.z();
      H(0, S::kYaw) = u.x() * (-s * lx - c * ly) + u.y() * (c * lx - s * ly);
      return true;
    }
    case MeasKind::kGyroZ:
      z_pred[0] = x[S::kVyaw];
      H(0, S::kVyaw) = 1.0;
      if constexpr (S::kGyroBiasIndex >= 0) {
        z_pred[0] += x[S::kGyroBiasIndex];
        H(0, S::kGyroBiasIndex) = 1.0;
      }
      return true;
    case MeasKind::kAccelXY: {
      // Acceleration of the IMU point r in base_link: a + w x (w x r) = a - w^2 r_xy. The angular
      // acceleration term alpha x r is not in the state: preprocessing takes it off the
      // measurement (fusion/yaw_acceleration.hpp).
      const double w = x[S::kVyaw];
      z_pred[0] = x[S::kAx] - w * w * m.lever.x();
      z_pred[1] = x[S::kAy] - w * w * m.lever.y();
      H(0, S::kAx) = 1.0;
      H(1, S::kAy) = 1.0;
      H(0, S::kVyaw) = -2.0 * w * m.lever.x();
      H(1, S::kVyaw) = -2.0 * w * m.lever.y();
      return true;
    }
    case MeasKind::kAccelGravity:
      if constexpr (requires { S::kRoll; S::kPitch; S::kAx; }) {
        // R = Rz(yaw) Ry(pitch) Rx(roll); R^T e_z = (-sin p, sin r cos p, cos r cos p): yaw drops out.
        // H has the acceleration columns only: the state's roll and pitch take gravity off, as
        // robot_localization does for an IMU without orientation, and the reading does not
        // correct them. With the roll and pitch columns in H the filter explained the robot's
        // accelerations as tilt (test2.bag without orientation: roll -0.29 rad against -0.06
        // with it), since in this constant-acceleration model a tilt and an acceleration look
        // alike to the accelerometer.
        const double sr = std::sin(x[S::kRoll]), cr = std::cos(x[S::kRoll]);
        const double sp = std::sin(x[S::kPitch]), cp = std::cos(x[S::kPitch]);
        const double up[3] = {-sp, sr * cp, cr * cp};
        for (int i = 0; i < dim; ++i) {
          const int axis = m.index[i] - S::kAx;
          if (axis < 0 || axis > 2) return false;
          z_pred[i] = x[m.index[i]] + m.gravity_mps2 * up[axis];
          H(i, m.index[i]) = 1.0;
        }
        return true;
      }
      return false;
    case MeasKind::kReset: return false;  // Not a measurement: the engine applies it (FusionEngine::apply_reset).
  }
  return false;
}

}  // namespace fusionmap::fusion
