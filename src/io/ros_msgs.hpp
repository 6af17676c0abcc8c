#pragma once
// Decoders and encoders of the ROS 1 messages fusionmap reads from bags (ROS serialisation:
// little-endian, strings as u32 length + bytes, fixed arrays inline, variable arrays as u32 count
// + elements). A message too short or with trailing bytes is an Error. The encoders write what
// the decoders read (tests and tools that make bags).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <cstdint>
#include <optional>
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

/// geometry_msgs/PoseWithCovarianceStamped
struct PoseWithCovarianceStamped {
  Header header;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();  ///< x y z roll pitch yaw.
};

/// geometry_msgs/TwistWithCovarianceStamped
struct TwistWithCovarianceStamped {
  Header header;
  Eigen::Vector3d linear = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
};

/// sensor_msgs/Range (ultrasound or infrared distance).
struct Range {
  Header header;
  uint8_t radiation_type = 0;   ///< 0 ultrasound, 1 infrared.
  float field_of_view = 0.0f;   ///< rad.
  float min_range = 0.0f, max_range = 0.0f, range = 0.0f;  ///< m.
};

/// geometry_msgs/TransformStamped: child_frame_id's pose in header.frame_id.
struct TransformStamped {
  Header header;
  std::string child_frame_id;
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

/// tf2_msgs/TFMessage (the /tf and /tf_static topics).
struct TfMessage {
  std::vector<TransformStamped> transforms;
};

/// marvelmind_nav/hedge_pos_a, and hedge_pos_ang with the paired beacons' angle. Field order as
/// the vendor's ROS driver fills them: address, timestamp_ms, x_m, y_m, z_m, flags[, angle].
struct HedgePos {
  uint8_t address = 0;
  int64_t timestamp_ms = 0;
  double x_m = 0.0, y_m = 0.0, z_m = 0.0;
  uint8_t flags = 0;                ///< Marvelmind flags: bit0 = coordinates not valid.
  std::optional<double> angle_deg;  ///< hedge_pos_ang only.
};

/// sensor_msgs/Image: rows of `step` bytes, in `encoding` (rgb8, bgr8, mono8, 16UC1, 32FC1, ...).
struct Image {
  Header header;
  uint32_t height = 0, width = 0;
  std::string encoding;
  uint8_t is_bigendian = 0;
  uint32_t step = 0;
  std::vector<uint8_t> data;
};

/// sensor_msgs/CameraInfo (the parts a pinhole camera needs; the rest is read and kept).
struct CameraInfo {
  Header header;
  uint32_t height = 0, width = 0;
  std::string distortion_model;
  std::vector<double> D;
  std::array<double, 9> K{};   ///< Row-major: fx 0 cx; 0 fy cy; 0 0 1.
  std::array<double, 9> R{};
  std::array<double, 12> P{};
  uint32_t binning_x = 0, binning_y = 0;
  uint32_t roi_x_offset = 0, roi_y_offset = 0, roi_height = 0, roi_width = 0;
  uint8_t roi_do_rectify = 0;
};

/// sensor_msgs/Imu's convention: a covariance whose first entry is -1 means the message does not
/// provide that quantity.
inline bool covariance_absent(const Eigen::Matrix3d& cov) { return std::abs(cov(0, 0) + 1.0) < 1e-9; }

Imu decode_imu(const std::vector<uint8_t>& data);
Image decode_image(const std::vector<uint8_t>& data);
CameraInfo decode_camera_info(const std::vector<uint8_t>& data);
Odometry decode_odometry(const std::vector<uint8_t>& data);
PoseWithCovarianceStamped decode_pose_with_covariance(const std::vector<uint8_t>& data);
TwistWithCovarianceStamped decode_twist_with_covariance(const std::vector<uint8_t>& data);
Range decode_range(const std::vector<uint8_t>& data);
TfMessage decode_tf_message(const std::vector<uint8_t>& data);
HedgePos decode_hedge_pos(const std::vector<uint8_t>& data, bool with_angle);

std::vector<uint8_t> encode(const Imu& m);
std::vector<uint8_t> encode(const Image& m);
std::vector<uint8_t> encode(const CameraInfo& m);
std::vector<uint8_t> encode(const Odometry& m);
std::vector<uint8_t> encode(const PoseWithCovarianceStamped& m);
std::vector<uint8_t> encode(const TwistWithCovarianceStamped& m);
std::vector<uint8_t> encode(const Range& m);
std::vector<uint8_t> encode(const TfMessage& m);
std::vector<uint8_t> encode(const HedgePos& m);

/// The message definition the Marvelmind decoders assume, as a bag's connection record stores it.
std::string hedge_pos_definition(bool with_angle);
/// Checks a recorded definition of hedge_pos_a / hedge_pos_ang against the layout decoded here
/// (comments and blank lines aside); throws Error naming `where` and the first field that
/// differs. An empty definition (a bag writer that stored none) is accepted.
void check_hedge_pos_definition(const std::string& definition, bool with_angle, const std::string& where);

}  // namespace fusionmap::ros
