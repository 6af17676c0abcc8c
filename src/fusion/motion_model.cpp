#include "fusion/motion_model.hpp"

#include <cmath>

#include "core/angles.hpp"

namespace fusionmap::fusion {

void PlanarMotionModel::predict(Vec<N>& x, double dt, Mat<N>* F) {
  using S = PlanarState;
  const double c = std::cos(x[S::kYaw]), s = std::sin(x[S::kYaw]);
  const double vx = x[S::kVx], vy = x[S::kVy], w = x[S::kVyaw], ax = x[S::kAx], ay = x[S::kAy];
  const double dt2 = 0.5 * dt * dt;
  // Displacement in the body frame: u = v dt + a dt^2 / 2, rotated into the world by yaw.
  const double ux = vx * dt + ax * dt2, uy = vy * dt + ay * dt2;
  if (F) {
    F->setIdentity();
    (*F)(S::kX, S::kYaw) = -s * ux - c * uy;
    (*F)(S::kY, S::kYaw) = c * ux - s * uy;
    (*F)(S::kX, S::kVx) = c * dt;
    (*F)(S::kX, S::kVy) = -s * dt;
    (*F)(S::kY, S::kVx) = s * dt;
    (*F)(S::kY, S::kVy) = c * dt;
    (*F)(S::kX, S::kAx) = c * dt2;
    (*F)(S::kX, S::kAy) = -s * dt2;
    (*F)(S::kY, S::kAx) = s * dt2;
    (*F)(S::kY, S::kAy) = c * dt2;
    (*F)(S::kYaw, S::kVyaw) = dt;
    (*F)(S::kVx, S::kAx) = dt;
    (*F)(S::kVy, S::kAy) = dt;
    (*F)(S::kVx, S::kVy) = w * dt;
    (*F)(S::kVx, S::kVyaw) = vy * dt;
    (*F)(S::kVy, S::kVx) = -w * dt;
    (*F)(S::kVy, S::kVyaw) = -vx * dt;
  }
  x[S::kX] += c * ux - s * uy;
  x[S::kY] += s * ux + c * uy;
  x[S::kYaw] = wrap_angle(x[S::kYaw] + w * dt);
  // Body-frame velocity in a rotating frame: dv/dt = a - w x v. Without the transport term an
  // accelerometer's centripetal reading would wrongly grow vy in every turn.
  x[S::kVx] += (ax + w * vy) * dt;
  x[S::kVy] += (ay - w * vx) * dt;
}

void Full3DMotionModel::predict(Vec<N>& x, double dt, Mat<N>* F) {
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
  // Euler-angle rates from body rates: rpy_dot = E(roll, pitch) w.
  const double sec = 1.0 / cp, tp = sp * sec;
  Eigen::Matrix3d E;
  E << 1, sr * tp, cr * tp, 0, cr, -sr, 0, sr * sec, cr * sec;
  if (F) {
    F->setIdentity();
    // Derivatives of R u through the elementary rotations, dR_a/da = R_a [e_a]x:
    //   d/droll = R (e_x x u),  d/dpitch = Rz Ry (e_y x Rx u),  d/dyaw = e_z x (R u).
    const Eigen::Vector3d Rxu = Rx * u;
    F->block<3, 1>(S::kX, S::kRoll) = R * Eigen::Vector3d(0.0, -u.z(), u.y());
    F->block<3, 1>(S::kX, S::kPitch) = Rzy * Eigen::Vector3d(Rxu.z(), 0.0, -Rxu.x());
    F->block<3, 1>(S::kX, S::kYaw) = Eigen::Vector3d(-Ru.y(), Ru.x(), 0.0);
    F->block<3, 3>(S::kX, S::kVx) = R * dt;
    F->block<3, 3>(S::kX, S::kAx) = R * dt2;
    Eigen::Matrix3d dE_droll, dE_dpitch;
    dE_droll << 0, cr * tp, -sr * tp, 0, -sr, -cr, 0, cr * sec, -sr * sec;
    const double sec2 = sec * sec;
    dE_dpitch << 0, sr * sec2, cr * sec2, 0, 0, 0, 0, sr * sec * tp, cr * sec * tp;
    F->block<3, 1>(S::kRoll, S::kRoll) += dE_droll * w * dt;
    F->block<3, 1>(S::kRoll, S::kPitch) += dE_dpitch * w * dt;
    F->block<3, 3>(S::kRoll, S::kVroll) = E * dt;
    F->block<3, 3>(S::kVx, S::kAx) = Eigen::Matrix3d::Identity() * dt;
  }
  x.segment<3>(S::kX) += Ru;
  const Eigen::Vector3d rpy = x.segment<3>(S::kRoll) + E * w * dt;
  x[S::kRoll] = wrap_angle(rpy.x());
  x[S::kPitch] = wrap_angle(rpy.y());
  x[S::kYaw] = wrap_angle(rpy.z());
  x.segment<3>(S::kVx) += a * dt;
}

}  // namespace fusionmap::fusion
