#pragma once
// Fusion configuration, loaded from YAML. Names follow robot_localization where the meaning is
// the same (frequency, sensor_timeout, two_d_mode, process_noise_covariance,
// initial_estimate_covariance, <sensor>.config, rejection thresholds, history_length).
// config/paper_robot.yaml explains every key.
#include <Eigen/Geometry>
#include <array>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fusion/health_config.hpp"
#include "fusion/measurement.hpp"
#include "fusion/range_mixture.hpp"
#include "fusion/range_scale.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

/// Settings every sensor has.
struct SensorCommon {
  bool enabled = true;                          ///< Fuse this sensor at all.
  std::array<bool, kRlCount> config{};          ///< Which variables to fuse, robot_localization order.
  double rejection_threshold = kNoGate;         ///< Mahalanobis gate in sigmas; .inf disables it.
  double timeout_s = 0.5;                       ///< No data for this long flags the sensor as timed out.
  int max_consecutive_rejections = 0;           ///< After this many gated in a row, apply the next ungated (0 = never).
  /// Heavy-tailed error model inside the gate (key robust_loss: none, huber or cauchy;
  /// fusion/measurement.hpp): beyond robust_scale sigmas a measurement counts for less.
  RobustLoss robust_loss = RobustLoss::kNone;
  double robust_scale = 2.0;                    ///< The loss's k, sigmas (Huber: 1.345 to 2; Cauchy: 2.385 is the usual).
  /// The sensor's mounting in base_link (key T_base_sensor: {xyz, rpy}); when given it overrides
  /// calibration.yaml. The IPS takes its xyz as the mobile beacon's lever arm, the paired heading
  /// its yaw as the pair's axis, the IMU the whole transform (to its optical frame).
  std::optional<Eigen::Isometry3d> T_base_sensor;
};

struct IpsConfig : SensorCommon {
  std::string mode = "position";   ///< "position": fuse the (x, y) fix; "ranges": fuse raw beacon distances.
  double noise_m = 0.02;           ///< Std of each fix coordinate, m.
  double range_noise_m = 0.015;    ///< Std of each raw distance, m (mode "ranges").
  bool delay_from_data = true;     ///< Use the time-since-emission field as the latency.
  double delay_s = 0.0;            ///< Fixed latency when delay_from_data is false, s.
  /// Added to the latency in both cases: the host-side delay the device cannot report (USB or
  /// serial buffering, scheduling), s. Measure it once on the robot (docs/fusion.md).
  double host_delay_s = 0.0;
  /// Mode "ranges" without 3 ranges at one stamp (anchors ranged round-robin): the ranges of this
  /// long a window are multilaterated together for the start (widened until they reach 3
  /// anchors; fusion/start_fix.hpp), s.
  double start_window_s = 0.5;
  /// Mode "ranges": correct each range with the LOS or NLOS component of an error mixture fitted
  /// online (key `mixture`, fusion/range_mixture.hpp); its LOS start std is range_noise_m.
  RangeMixtureConfig mixture;
  /// Mode "ranges": the range scale (the speed of sound's error) estimated online on top of
  /// calibration.yaml's ips.range_scale (key `online_scale`, fusion/range_scale.hpp).
  RangeScaleConfig online_scale;
};

/// The heading of paired mobile beacons (ips_heading.csv): fused as a direct yaw measurement,
/// latency compensated like the fixes, with calibration.yaml's paired_axis_yaw_in_base_rad taken off.
struct IpsHeadingConfig : SensorCommon {
  /// Std of one heading, rad: about sqrt(2) x (each hedgehog's own position error) / baseline
  /// (1 cm over 0.30 m: 0.047 rad).
  double noise_rad = 0.05;
};

struct WheelConfig : SensorCommon {
  /// How the dataset gives the wheels: "ticks" (wheels.csv, the noise values below), "speeds"
  /// (wheel_speeds.csv, left and right speeds with their variances per row) or "twist"
  /// (body_twist.csv, vx vy vyaw with their variances per row).
  std::string input = "ticks";
  double vx_noise_mps = 0.01;      ///< Std of the forward speed from the encoders, m/s.
  double vy_noise_mps = 0.005;     ///< Std of the zero lateral speed (non-holonomic constraint), m/s.
  double vyaw_noise_radps = 0.05;  ///< Std of the yaw rate from the encoders, rad/s.
  /// Recover the sampling instants from the arrival stamps (fusion/stamp_dejitter.hpp) before
  /// differencing the ticks; false = difference the stamps as they are.
  bool dejitter_stamps = true;
  /// Input "speeds": what a row's stamp means. "instant": the speeds at that time; "end_of_interval":
  /// the mean speeds over the interval since the previous row (what a motor controller that
  /// differences its encoders reports), fused at the interval's midpoint.
  std::string speeds_stamp = "instant";
  /// Without a gyro (the wheels' yaw rate fused instead): raise the yaw rate's process noise to
  /// what the wheels' own yaw-rate changes need (fusion/process_noise.hpp). No effect with a gyro.
  bool derive_yaw_rate_noise = true;
};

struct ImuConfig : SensorCommon {
  double gyro_noise_radps = 0.01;          ///< Std of one gyro sample, rad/s.
  double accel_noise_mps2 = 0.1;           ///< Std of one accelerometer sample (also covers what the model leaves out), m/s^2.
  bool remove_gravitational_acceleration = true;  ///< Subtract gravity from the accelerometer (robot_localization's flag).
  double calibrate_at_rest_s = 1.0;        ///< Average gyro and accel over this first rest period to remove their biases; 0 = off.
  /// Window of the gyro's yaw-rate slope that estimates the yaw acceleration, whose lever-arm term
  /// is taken off the accelerometer (fusion/yaw_acceleration.hpp), s; 0 = off (the default, see
  /// docs/fusion.md; 0.05 is the measured setting).
  double angular_acceleration_window_s = 0.0;
};

/// A relative pose source such as visual odometry: base_link poses in the source's own frame.
struct PoseSourceConfig : SensorCommon {
  std::string file = "vo.tum";     ///< TUM trajectory inside the dataset directory (or --vo on the command line).
  bool differential = true;        ///< Fuse consecutive poses as a body twist (robot_localization's `differential`).
  double position_noise_m = 0.02;  ///< Std of x, y when fused as absolute poses, m.
  double yaw_noise_rad = 0.02;     ///< Std of yaw when fused as absolute poses, rad.
  double linear_noise_mps = 0.02;  ///< Std of the differential vx, vy, m/s.
  double angular_noise_radps = 0.02;  ///< Std of the differential vyaw, rad/s.
};

struct FusionConfig {
  std::string source = "<defaults>";       ///< Where this configuration came from (for messages).
  double frequency = 10.0;                 ///< Output rate, Hz (the paper's IPS-synchronised 10 Hz); 0 = every measurement.
  double sensor_timeout = 0.5;             ///< Global timeout: with no measurement for this long the filter only predicts, s.
  bool two_d_mode = true;                  ///< Planar state (the paper's); false = full 3D 15-state filter.
  bool estimate_gyro_bias = true;          ///< Planar mode: estimate the gyro z bias as a state.
  bool estimate_wheel_slip = true;         ///< Planar mode: estimate the wheels' slip per rad/s of yaw rate as a state.
  double history_length = 1.0;             ///< How far back late measurements may arrive and be replayed, s.
  double max_time_jump = 10.0;             ///< A stamp this far ahead of the filter is refused as corrupt, unless confirmed (fusion/engine.hpp), s.
  bool initialize_from_ips = true;         ///< Take the initial x, y from the first IPS fix.
  /// Start this many filters at headings spread evenly round the circle from initial_state's yaw,
  /// and keep the one the IPS fixes agree with (fusion/heading_hypotheses.hpp); 1 = the one
  /// configured heading only.
  int heading_hypotheses = 4;
  std::vector<double> initial_state;       ///< Initial state (state order); empty = zeros.
  std::vector<double> process_noise_covariance;     ///< Diagonal of Q (per second), state order.
  std::vector<double> initial_estimate_covariance;  ///< Diagonal of P0, state order.
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_link_frame = "base_link";
  std::string world_frame = "map";         ///< The frame the state's pose is in (map for absolute sources).
  IpsConfig ips;
  IpsHeadingConfig ips_heading;
  WheelConfig wheels;
  ImuConfig imu;
  PoseSourceConfig visual_odometry;
  HealthConfig health;

  int state_dim() const { return two_d_mode ? int{PlanarState::kDim} : int{Full3DState::kDim}; }
  /// Fills empty vectors with the mode's defaults and checks every value; throws ConfigError naming the key.
  void finalize();
};

/// The reference configuration for the paper's robot (what config/paper_robot.yaml sets).
FusionConfig default_fusion_config();
FusionConfig load_fusion_config(const std::string& path);
/// Path of a file in the repository's config/ folder.
std::string builtin_config_path(const std::string& name);

}  // namespace fusionmap::fusion
