#pragma once
// The 3D filter on ROS 1 bag input, fused as robot_localization's ekf node does (15 states;
// sensor masks; IMU split into orientation, angular velocity and linear acceleration; gravity
// removed using the IMU's own orientation; covariances from the messages). The config maps topics
// to sources by message type: nav_msgs/Odometry (odometry), sensor_msgs/Imu (imu),
// geometry_msgs/PoseWithCovarianceStamped (pose), geometry_msgs/TwistWithCovarianceStamped
// (twist), marvelmind_nav/hedge_pos_a and hedge_pos_ang (ips: the mobile beacon's position with
// its lever arm, and the paired beacons' heading), sensor_msgs/Range (range: a distance to the
// anchor its frame_id names). Configured by YAML, e.g. config/robot_localization_test2.yaml.
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "fusion/engine.hpp"
#include "fusion/health.hpp"
#include "fusion/extrinsics.hpp"
#include "io/rosbag.hpp"
#include "io/trajectory.hpp"

namespace fusionmap::fusion {

/// A per-part gate that is not set: the source's rejection_threshold applies.
inline constexpr double kUnsetGate = std::numeric_limits<double>::quiet_NaN();

/// The message type a source reads: its list in the config.
enum class SourceKind { kOdometry, kImu, kPose, kTwist, kIps, kRange };

struct BagSource {
  std::string topic;                        ///< Bag topic.
  std::array<bool, kRlCount> config{};      ///< Variables to fuse, robot_localization order.
  double rejection_threshold = kNoGate;     ///< Mahalanobis gate, sigmas.
  /// robot_localization's per-part gates, sigmas (NaN: rejection_threshold): [0] the pose part
  /// (odometry pose, pose, IMU orientation), [1] the twist part (odometry twist, twist, IMU
  /// angular velocity), [2] the IMU's linear acceleration.
  std::array<double, 3> part_rejection_threshold{kUnsetGate, kUnsetGate, kUnsetGate};
  /// robot_localization's `_differential` (odometry, pose, imu): the pose part is fused as the
  /// velocity between consecutive messages instead of as a pose.
  bool differential = false;
  /// robot_localization's `_relative` (odometry, pose, imu): poses are fused relative to the
  /// source's first message, which becomes the zero point.
  bool relative = false;
  bool remove_gravitational_acceleration = false;  ///< IMU only: subtract gravity before fusing accelerations.
  /// The sensor's mounting (key T_base_sensor); without it, from the bag's static transforms,
  /// then calibration.yaml, then the identity (fusion/extrinsics.hpp).
  std::optional<Eigen::Isometry3d> T_base_sensor;
  /// ips and range sources, whose messages carry no covariance: the std of each coordinate or
  /// distance, m.
  double noise_m = 0.02;
  /// ips (hedge_pos_ang) sources: the std of the paired beacons' heading, rad.
  double heading_noise_rad = 0.05;
  /// ips sources: the mobile beacon's address; fixes of other beacons on the topic are skipped
  /// and counted (-1: any).
  int address = -1;
  /// ips sources: the fixes' latency, s. hedge_pos messages have no header: a fix is stamped
  /// when it was recorded or received, minus this.
  double delay_s = 0.0;
  /// range sources: anchor positions in the world frame by frame name; anchors not listed are
  /// looked up in the bag's /tf_static from world_frame.
  std::map<std::string, Eigen::Vector3d> anchors;
};

struct BagFusionConfig {
  std::string source = "<defaults>";
  double frequency = 50.0;         ///< Output rate, Hz.
  double sensor_timeout = 0.1;     ///< robot_localization's sensor_timeout, s (reported, not used to gate).
  double history_length = 0.5;     ///< Late-arrival window, s.
  double max_time_jump = 10.0;     ///< A stamp this far ahead of the filter is taken as corrupt (EngineOptions), s.
  double gravitational_acceleration = 9.80665;  ///< m/s^2.
  std::string base_link_frame = "base_link";    ///< The robot's body frame, as the bag's transforms name it.
  std::string world_frame = "odom";             ///< The frame the state is in (range anchors are looked up from it).
  /// REP-105's map frame: with absolute sources (ips, range), `fuse-bag` and the node estimate
  /// map -> base_link in it beside the continuous odom -> base_link (fusion/rep105.hpp).
  std::string map_frame = "map";
  /// From `fuse-bag --calibration`: calibration.yaml's T_base_imu, for IMU sources that neither
  /// the config nor the bag's transforms place.
  std::optional<Eigen::Isometry3d> calibration_T_base_imu;
  /// Q, applied as Q dt: 15 diagonal values or the full 15 x 15 matrix (row-major).
  std::vector<double> process_noise_covariance;
  /// P0: 15 diagonal values or the full 15 x 15 matrix (row-major).
  std::vector<double> initial_estimate_covariance;
  /// robot_localization's two_d_mode: every odometry, imu, pose and twist message also fuses
  /// z, roll, pitch, vz, vroll, vpitch and az as 0 with variance 1e-6 (its forceTwoD), so the
  /// 3D filter stays in the plane.
  bool two_d_mode = false;
  /// The global estimate of REP-105 fusion (fusion/rep105.hpp): an ips source's first fix
  /// places the robot, resetting x and y to it (variance noise_m^2 plus the lever arm's), before
  /// it corrects. Until then the estimate is the local one's.
  bool place_at_first_fix = false;
  std::vector<double> initial_state;                ///< 15 values.
  std::vector<BagSource> odometry;  ///< nav_msgs/Odometry sources (odom0, odom1, ...).
  std::vector<BagSource> imu;       ///< sensor_msgs/Imu sources (imu0, ...).
  std::vector<BagSource> pose;      ///< geometry_msgs/PoseWithCovarianceStamped sources (pose0, ...).
  std::vector<BagSource> twist;     ///< geometry_msgs/TwistWithCovarianceStamped sources (twist0, ...).
  std::vector<BagSource> ips;       ///< marvelmind_nav/hedge_pos_a or hedge_pos_ang sources.
  std::vector<BagSource> range;     ///< sensor_msgs/Range sources (UWB-style anchors).
  /// The state checks of fusion/health.hpp (finite, speed, yaw rate) after every measurement and
  /// on every output. The 3D path has no re-localising reset and no absolute-sensor window yet.
  HealthConfig health;
};

BagFusionConfig load_bag_fusion_config(const std::string& path);

/// Reads a source's options from keys named `prefix` + config, remove_gravitational_acceleration
/// (imu), differential and relative (odometry, pose, imu), noise_m (ips, range),
/// heading_noise_rad (ips), anchors (range) and T_base_sensor: the
/// bag config's keys with an empty prefix, fusionmap_node's with "odom0_", "ips0_"...
/// Not the topic or the gate, which the two name differently.
void read_source_options(YamlReader& r, const std::string& prefix, SourceKind kind, BagSource& s);

/// Throws ConfigError naming `key` unless the mask selects only variables a source of this kind
/// measures, and at least one.
void check_source_mask(const std::string& file, const std::string& key, const std::array<bool, kRlCount>& mask,
                       SourceKind kind);

/// Every value the filter will use, checked in one place; errors name `file` and the key.
void validate_bag_fusion_config(const std::string& file, const BagFusionConfig& c);

struct BagFusionRun {
  Trajectory filtered;                 ///< base_link in the world frame at `frequency`.
  Vec<15> final_state = Vec<15>::Zero();
  Mat<15> final_covariance = Mat<15>::Identity();
  double final_time = 0.0;
  std::vector<SensorStats> stats;
  HealthReport health;                 ///< What the state checks found (fusion/health.hpp).
  long covariance_repairs = 0;         ///< Variances below 1e-9 raised to 1e-9 (robot_localization's repair).
  long absent_imu_parts = 0;           ///< IMU orientation / rate / acceleration parts flagged absent (covariance[0] = -1).
  long ips_invalid = 0;                ///< hedge_pos messages flagged "coordinates not valid": skipped.
  long ranges_out_of_limits = 0;       ///< Range messages outside [min_range, max_range]: skipped.
  long ips_other_address = 0;          ///< hedge_pos fixes of another beacon than the source's address: skipped.
  /// _differential sources: messages stamped at or before the previous one (no velocity from
  /// them): not fused, and the next velocity is taken from them.
  long differential_skipped = 0;
  /// Pose messages in a frame /tf_static does not connect to the estimate's world_frame (a pose
  /// in map for an odom-frame estimate: only the dynamic /tf has map -> odom): skipped, never
  /// fused as if in world_frame. The frames, for the log.
  long pose_frame_unknown = 0;
  std::set<std::string> pose_frames_unknown;
  long messages = 0;
  /// Measurements given to the engine after the one that started it: each ends in exactly one
  /// of the stats' outcomes (accepted, gated, other, too old, duplicate, time jump, bad stamp).
  long measurements = 0;
  long unstamped_before_start = 0;     ///< BagFusionStream: measurements with a non-finite stamp before the filter started, dropped.
  std::vector<Extrinsic> extrinsics;   ///< Each source's mounting transform and where it came from.
};

BagFusionRun fuse_bag(const Bag& bag, const BagFusionConfig& cfg);
/// The topics fuse_bag reads: every configured source's, and /tf and /tf_static for mountings
/// (read_bag's filter, so that a bag with images loads only these).
std::set<std::string> bag_fusion_topics(const BagFusionConfig& cfg);

using BagEngine = FusionEngine<Full3DMotionModel>;

/// The index of the first direct measurement with a finite stamp, value and covariance
/// (ms.size() if none): the one that starts the filter.
std::size_t initial_measurement(const std::vector<Measurement>& ms);

/// The engine started from `first`, as robot_localization starts from its first measurement:
/// the fused variables take its values and covariance, the others initial_state and
/// initial_estimate_covariance. `first` is not also applied as a correction.
std::unique_ptr<BagEngine> start_bag_engine(const BagFusionConfig& cfg, const Measurement& first);

}  // namespace fusionmap::fusion
