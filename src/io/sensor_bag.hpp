#pragma once
// A dataset's proprioceptive and IPS streams written as a ROS 1 bag, as the paper robot's drivers
// would have recorded them (config/fusionmap_node_paper.yaml reads these topics):
//   - the wheels as nav_msgs/Odometry from the base's controller: the twist (vx, vyaw) between
//     consecutive encoder readings and the dead-reckoned pose, child frame base_link;
//   - the D435i IMU as realsense2_camera publishes it with unite_imu_method linear_interpolation:
//     sensor_msgs/Imu at the gyro's stamps, the accelerometer interpolated to them, no orientation
//     (covariance[0] = -1), in the IMU's optical frame, placed by /tf_static from calibration.yaml;
//   - the IPS fixes as marvelmind_nav/hedge_pos_a, recorded at their receive time (the message has
//     no header), the device timestamp in timestamp_ms.
// Message definitions are not stored (the readers here accept that); the md5sums are ROS's.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset.hpp"

#include "io/rosbag_writer.hpp"

namespace fusionmap {

struct SensorBagOptions {
  std::string odom_topic = "/odom";                    ///< nav_msgs/Odometry.
  std::string imu_topic = "/imu/data";                 ///< sensor_msgs/Imu.
  std::string ips_topic = "/hedge_pos_a";              ///< marvelmind_nav/hedge_pos_a.
  std::string base_frame = "base_link";
  std::string odom_frame = "odom";
  std::string imu_frame = "camera_imu_optical_frame";
  double wheel_speed_var = 1e-4;   ///< Odometry twist variance of vx, (m/s)^2.
  double wheel_yaw_rate_var = 4e-4;  ///< Of vyaw, (rad/s)^2.
  double gyro_var = 1e-5;          ///< Imu angular velocity variance, (rad/s)^2.
  double accel_var = 4e-4;         ///< Imu linear acceleration variance, (m/s^2)^2.
  BagWriteOptions write;           ///< Compression, chunk size, index.
  /// The wheels as these body twists (base_link, with their variances) instead of the twist
  /// between encoder readings: e.g. fusion::wheel_twists, the planar pipeline's own wheel
  /// measurements, each stamped at its time. The pose is dead-reckoned from them.
  std::optional<std::vector<TwistSample>> wheel_twist;
  /// The IMU as realsense2_camera publishes it without unite_imu_method: the gyro and the
  /// accelerometer each on its topic at its own stamps, the absent part's covariance[0] = -1.
  bool imu_separate = false;
  std::string gyro_topic = "/camera/gyro/sample";    ///< With imu_separate.
  std::string accel_topic = "/camera/accel/sample";  ///< With imu_separate.
};

struct SensorBagResult {
  long odometry = 0, imu = 0, ips = 0;  ///< Messages written per stream.
  uint64_t bytes = 0;
};

/// Throws Error naming the dataset when a sensor file is missing or malformed, or the bag when it
/// cannot be written.
SensorBagResult write_sensor_bag(const std::string& dataset_dir, const std::string& bag_path,
                                 const SensorBagOptions& opt = {});

}  // namespace fusionmap
