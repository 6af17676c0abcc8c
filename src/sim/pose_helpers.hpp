#pragma once
// Ground-truth frame helpers shared by the sensor simulators.
#include <Eigen/Geometry>

#include "sim/trajectory.hpp"

namespace fusionmap {

/// T_map_base of a planar kinematic state (base_link on the floor, z = 0).
inline Eigen::Isometry3d T_map_base(const KinematicState& s) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(s.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(s.x, s.y, 0.0);
  return T;
}

}  // namespace fusionmap
