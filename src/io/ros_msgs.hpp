#pragma once
// Decoders of the ROS 1 messages fusionmap reads from bags (ROS serialisation: little-endian,
// strings as u32 length + bytes, fixed arrays inline). A message too short or with trailing
// bytes is an Error.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fusionmap::ros {

struct Header {
  uint32_t seq = 0;
  double stamp = 0.0;  ///< s.
  std::string frame_id;
};

/// sensor_msgs/Imu
struct Imu {
  Header header;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d orientation_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d angular_velocity_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d linear_acceleration_covariance = Eigen::Matrix3d::Zero();
};

/// nav_msgs/Odometry
struct Odometry {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> pose_covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();   ///< Twist in child_frame_id.
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> twist_covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

Imu decode_imu(const std::vector<uint8_t>& data);
Odometry decode_odometry(const std::vector<uint8_t>& data);

}  // namespace fusionmap::ros
