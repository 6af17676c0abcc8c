#pragma once
// Angle helpers and planar/3D rotation conversions (REP-103: x forward, y left, z up; yaw about +z).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace fusionmap {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGravity = 9.80665;  ///< Standard gravity, m/s^2.

/// Wraps an angle to [-pi, pi).
double wrap_angle(double a);

/// Quaternion of a pure yaw rotation about +z.
Eigen::Quaterniond quat_from_yaw(double yaw_rad);

/// Yaw (rotation about +z) of a rotation, ZYX convention.
double yaw_from_quat(const Eigen::Quaterniond& q);

/// Roll, pitch, yaw (ZYX / RPY as in tf2) of a rotation.
Eigen::Vector3d rpy_from_quat(const Eigen::Quaterniond& q);

/// Rotation from roll, pitch, yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Quaterniond quat_from_rpy(double roll, double pitch, double yaw);

/// Rotation of a 2D vector by an angle.
inline Eigen::Vector2d rotate2(double angle, const Eigen::Vector2d& v) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

}  // namespace fusionmap
