#pragma once
// The rotation prior between two camera frames from the IMU gyro: rates integrated on SO(3)
// (piecewise constant between samples), the bias removed, and the result expressed in the camera
// frame through the IMU-camera extrinsic.
#include <Eigen/Geometry>
#include <vector>

#include "io/dataset.hpp"

namespace fusionmap {

class GyroPrior {
 public:
  /// `imu`: the dataset's IMU rows (only gyro rows are used), sorted by time; R_camera_imu rotates
  /// IMU-frame vectors into the camera frame. The bias is the mean rate over the first
  /// `bias_rest_s` seconds (0: no bias removed).
  GyroPrior(const std::vector<ImuSample>& imu, const Eigen::Matrix3d& R_camera_imu, double bias_rest_s);

  bool empty() const { return t_.empty(); }
  /// Rotation of the camera at t1 in the camera at t0 (R_cam0_cam1). False when the gyro does not
  /// cover [t0, t1].
  bool rotation(double t0, double t1, Eigen::Matrix3d& R_cam0_cam1) const;
  const Eigen::Vector3d& bias() const { return bias_; }

 private:
  std::vector<double> t_;
  std::vector<Eigen::Vector3d> w_;  ///< Bias-free rates in the IMU frame.
  Eigen::Matrix3d R_camera_imu_;
  Eigen::Vector3d bias_ = Eigen::Vector3d::Zero();
};

}  // namespace fusionmap
