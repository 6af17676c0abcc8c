#pragma once
// Sensor mounting transforms (T_base_sensor) and where each came from. A sensor's transform is,
// in this order: the `T_base_sensor: {xyz: [x, y, z], rpy: [roll, pitch, yaw]}` key of its config
// entry (m, rad; R = Rz(yaw) Ry(pitch) Rx(roll), the fixed-axis convention of URDF and
// static_transform_publisher); the identity when the sensor's frame is base_link itself; the
// bag's /tf_static (and any /tf transform that never changes) chained from base_link to the
// sensor's frame; calibration.yaml; else the identity, said so. The measurements are then taken
// into base_link as robot_localization does, with the centripetal lever-arm term on accelerations.
#include <Eigen/Geometry>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/yaml_reader.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"

namespace fusionmap::fusion {

/// Reads an optional `T_base_sensor` key of a sensor entry; throws ConfigError naming the key.
std::optional<Eigen::Isometry3d> read_T_base_sensor(YamlReader& r, const std::string& key = "T_base_sensor");

/// The static transforms of a bag: every /tf_static transform, and every /tf transform whose
/// value stays the same (within 1e-9) throughout the bag.
class StaticTransforms {
 public:
  StaticTransforms() = default;
  explicit StaticTransforms(const Bag& bag);
  /// Adds the transforms of one /tf_static message (live input receives them one by one).
  void add_static(const ros::TfMessage& m);
  /// The pose of `frame` in `base` (T_base_frame), chaining transforms either way; empty when
  /// the two are not connected.
  std::optional<Eigen::Isometry3d> lookup(const std::string& base, const std::string& frame) const;
  std::size_t size() const { return edges_.size(); }

 private:
  struct Edge {
    std::string parent, child;
    Eigen::Isometry3d T_parent_child;
  };
  std::vector<Edge> edges_;
};

/// A sensor's transform and how it was found, for the output.
struct Extrinsic {
  std::string sensor;   ///< The topic.
  std::string frame;    ///< The messages' frame (frame_id, or child_frame_id for odometry twist).
  std::string source;   ///< "config", "base_link itself", "/tf_static", "calibration.yaml" or "identity (not found)".
  Eigen::Isometry3d T_base_sensor = Eigen::Isometry3d::Identity();
};

/// Picks the transform for one sensor by the order above.
Extrinsic resolve_extrinsic(const std::string& sensor, const std::string& frame, const std::string& base_frame,
                            const std::optional<Eigen::Isometry3d>& from_config, const StaticTransforms& tf,
                            const std::optional<Eigen::Isometry3d>& from_calibration);

/// An IMU message taken into base_link: orientation q_W_B = q_W_I q_B_I^-1, angular velocity
/// and acceleration rotated, covariances rotated (R C R^T), and the centripetal term
/// w x (w x r) of the lever arm r taken off the acceleration (the angular-acceleration term
/// needs the derivative of w and is left in the noise, as robot_localization leaves both).
ros::Imu imu_in_base(const ros::Imu& m, const Eigen::Isometry3d& T_base_imu);

/// The inverse of imu_in_base: what an IMU mounted at T_base_imu reads when base_link moves as `m`
/// says (for tests and for making bags).
ros::Imu imu_in_sensor(const ros::Imu& m, const Eigen::Isometry3d& T_base_imu);

/// An odometry message whose child frame is a sensor frame, taken to base_link: the pose
/// T_odom_base = T_odom_child T_base_child^-1; the twist v_B = R v_C - w_B x t, w_B = R w_C, with
/// its covariance rotated.
ros::Odometry odometry_in_base(const ros::Odometry& m, const Eigen::Isometry3d& T_base_child);

}  // namespace fusionmap::fusion
