#include "fusion/motion_model.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace fusionmap::fusion {

void PlanarMotionModel::predict_sparse(Vec<N>& x, double dt, JacobianValues* J) {
  using S = PlanarState;
  const double c = std::cos(x[S::kYaw]), s = std::sin(x[S::kYaw]);
  const double vx = x[S::kVx], vy = x[S::kVy], w = x[S::kVyaw], ax = x[S::kAx], ay = x[S::kAy];
  const double dt2 = 0.5 * dt * dt;
  // Displacement in the body frame: u = v dt + a dt^2 / 2, rotated into the world by yaw.
  const double ux = vx * dt + ax * dt2, uy = vy * dt + ay * dt2;
  if (J) {  // In pattern order (fusion/jacobian_patterns.hpp).
    *J = {-s * ux - c * uy, c * dt, -s * dt, c * dt2, -s * dt2,  // x by yaw, vx, vy, ax, ay
          c * ux - s * uy, s * dt, c * dt, s * dt2, c * dt2,     // y by the same
          dt,                                                    // yaw by vyaw
          w * dt, vy * dt, dt,                                   // vx by vy, vyaw, ax
          -w * dt, -vx * dt, dt};                                // vy by vx, vyaw, ay
  }
  x[S::kX] += c * ux - s * uy;
  x[S::kY] += s * ux + c * uy;
  x[S::kYaw] = wrap_angle(x[S::kYaw] + w * dt);
  // Body-frame velocity in a rotating frame: dv/dt = a - w x v. Without the transport term an
  // accelerometer's centripetal reading would wrongly grow vy in every turn.
  x[S::kVx] += (ax + w * vy) * dt;
  x[S::kVy] += (ay - w * vx) * dt;
}

void Full3DMotionModel::predict_sparse(Vec<N>& x, double dt, JacobianValues* J) {
  using S = Full3DState;
  const double roll = x[S::kRoll], pitch = x[S::kPitch], yaw = x[S::kYaw];
  const double cr = std::cos(roll), sr = std::sin(roll);
  const double cp = std::cos(pitch), sp = std::sin(pitch);
  const double cy = std::cos(yaw), sy = std::sin(yaw);
  Eigen::Matrix3d Rx, Ry, Rz;
  Rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  Ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  Rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  const Eigen::Matrix3d Rzy = Rz * Ry;
  const Eigen::Matrix3d R = Rzy * Rx;
  const Eigen::Vector3d v = x.segment<3>(S::kVx), w = x.segment<3>(S::kVroll), a = x.segment<3>(S::kAx);
  const double dt2 = 0.5 * dt * dt;
  const Eigen::Vector3d u = v * dt + a * dt2;
  const Eigen::Vector3d Ru = R * u;
  // Euler-angle rates from body rates: rpy_dot = E(roll, pitch) w. E is singular at pitch = +-90
  // degrees (gimbal lock, 1 / cos(pitch)); robot_localization's model has the same singularity.
  // The filter never predicts from a state outside in_domain(); should anyone else, |cos(pitch)|
  // is held at kMinCosPitch so that the result is at least finite.
  const double cp_safe = std::abs(cp) < kMinCosPitch ? std::copysign(kMinCosPitch, cp) : cp;
  const double sec = 1.0 / cp_safe, tp = sp * sec;
  Eigen::Matrix3d E;
  E << 1, sr * tp, cr * tp, 0, cr, -sr, 0, sr * sec, cr * sec;
  if (J) {  // In pattern order (fusion/jacobian_patterns.hpp).
    double* j = J->data();
    // Derivatives of R u through the elementary rotations, dR_a/da = R_a [e_a]x:
    //   d/droll = R (e_x x u),  d/dpitch = Rz Ry (e_y x Rx u),  d/dyaw = e_z x (R u).
    const Eigen::Vector3d Rxu = Rx * u;
    const Eigen::Vector3d d_roll = R * Eigen::Vector3d(0.0, -u.z(), u.y());
    const Eigen::Vector3d d_pitch = Rzy * Eigen::Vector3d(Rxu.z(), 0.0, -Rxu.x());
    const Eigen::Vector3d d_yaw(-Ru.y(), Ru.x(), 0.0);
    for (int i = 0; i < 3; ++i, j += 9) {  // Position rows: roll pitch yaw, vx vy vz, ax ay az.
      j[0] = d_roll[i];
      j[1] = d_pitch[i];
      j[2] = d_yaw[i];
      for (int k = 0; k < 3; ++k) {
        j[3 + k] = R(i, k) * dt;
        j[6 + k] = R(i, k) * dt2;
      }
    }
    Eigen::Matrix3d dE_droll, dE_dpitch;
    dE_droll << 0, cr * tp, -sr * tp, 0, -sr, -cr, 0, cr * sec, -sr * sec;
    const double sec2 = sec * sec;
    dE_dpitch << 0, sr * sec2, cr * sec2, 0, 0, 0, 0, sr * sec * tp, cr * sec * tp;
    const Eigen::Vector3d e_roll = dE_droll * w * dt, e_pitch = dE_dpitch * w * dt;
    // Orientation rows: roll, pitch (through E), then the body rates (E dt; E(1, 0) = E(2, 0) = 0).
    const double orientation_rows[13] = {e_roll[0], e_pitch[0], dt,           E(0, 1) * dt, E(0, 2) * dt,  // roll
                                         e_roll[1], e_pitch[1], E(1, 1) * dt, E(1, 2) * dt,                // pitch
                                         e_roll[2], e_pitch[2], E(2, 1) * dt, E(2, 2) * dt};               // yaw
    for (int k = 0; k < 13; ++k) j[k] = orientation_rows[k];
    j[13] = j[14] = j[15] = dt;  // Velocity rows: the accelerations.
  }
  x.segment<3>(S::kX) += Ru;
  const Eigen::Vector3d rpy = x.segment<3>(S::kRoll) + E * w * dt;
  x[S::kRoll] = wrap_angle(rpy.x());
  x[S::kPitch] = wrap_angle(rpy.y());
  x[S::kYaw] = wrap_angle(rpy.z());
  x.segment<3>(S::kVx) += a * dt;
}

}  // namespace fusionmap::fusion
