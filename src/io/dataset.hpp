#pragma once
// A fusionmap dataset directory (see docs/dataset_format.md):
//   groundtruth.txt        TUM, base_link in map (simulated data only)
//   groundtruth_twist.csv  body-frame velocity and acceleration of base_link (simulated data only)
//   ips.csv                IPS position fixes of the mobile beacon, with flags and latency
//   ips_ranges.csv         raw beacon distances
//   ips_heading.csv        optional heading of paired mobile beacons
//   wheels.csv             cumulative encoder ticks per wheel (or wheel_speeds.csv, or body_twist.csv)
//   imu.csv                gyro and accelerometer rows, unsynchronised, in the IMU's optical frame
//   calibration.yaml       beacons, lever arm, sensor extrinsics, wheel geometry
//   vo.tum                 optional visual odometry: base_link poses in the VO's own frame
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/calibration.hpp"
#include "io/trajectory.hpp"

namespace fusionmap {

/// Marvelmind position flags (SENSORS.md): bit0 = coordinates not valid.
inline constexpr uint8_t kIpsFlagInvalid = 0x01;
/// bit1 = the device's timestamp unit is milliseconds.
inline constexpr uint8_t kIpsFlagTimestampMs = 0x02;

/// One IPS position fix of the mobile beacon.
struct IpsFix {
  double t = 0.0;                ///< Host receive time, s.
  Eigen::Vector3d p_hedge_in_map = Eigen::Vector3d::Zero();  ///< Mobile beacon position, m.
  uint8_t flags = 0;             ///< Marvelmind flags byte.
  int address = 0;               ///< Mobile beacon address.
  double time_since_emission_s = 0.0;  ///< Age of the fix on receipt: the fix is for t - this.
  bool valid() const { return (flags & kIpsFlagInvalid) == 0; }
  double t_measured() const { return t - time_since_emission_s; }
};

/// One raw distance from the mobile beacon to a stationary beacon.
struct IpsRange {
  double t = 0.0;                       ///< Host receive time, s.
  double time_since_emission_s = 0.0;   ///< The ultrasound was emitted at t - this.
  int beacon_address = 0;               ///< The stationary beacon.
  double distance_m = 0.0;              ///< Measured distance, m.
  bool valid = true;                    ///< False when the beacon did not hear the pulse.
  /// UWB-style rows carry their anchor's position (map frame, m) and the distance's variance
  /// (m^2); without them the anchor comes from calibration.yaml and the variance from the config.
  std::optional<Eigen::Vector3d> anchor_in_map;
  double variance_m2 = 0.0;             ///< 0 = not given.
};

/// The heading paired mobile beacons report: the direction in the map of the axis between them
/// (the angle field of Marvelmind's position packets).
struct IpsHeading {
  double t = 0.0;                       ///< Host receive time, s.
  double yaw_rad = 0.0;                 ///< Heading of the pair's axis in the map, rad (CCW from map x).
  double time_since_emission_s = 0.0;   ///< The heading is for t - this.
  int address = 0;                      ///< Mobile beacon address of the position packet that carried it.
};

/// Cumulative encoder ticks of both wheels at one instant.
struct WheelTicks {
  double t = 0.0;      ///< Sample time, s.
  int64_t left = 0;    ///< Cumulative ticks of the left wheel (forward positive).
  int64_t right = 0;   ///< Cumulative ticks of the right wheel (forward positive).
};

/// Left and right wheel ground speeds at one instant, from a motor controller (wheel_speeds.csv).
struct WheelSpeeds {
  double t = 0.0;
  double left_mps = 0.0, right_mps = 0.0;     ///< Forward positive, m/s.
  double left_var = 0.0, right_var = 0.0;     ///< Their variances, (m/s)^2, > 0.
  /// The lateral speed's variance, (m/s)^2 (optional column lateral_var_m2ps2; 0 = not given:
  /// the fusion config's wheels.vy_noise_mps applies).
  double lateral_var = 0.0;
};

/// A measured body twist of base_link, e.g. a robot base's own odometry (body_twist.csv).
struct TwistSample {
  double t = 0.0;
  double vx = 0.0, vy = 0.0, vyaw = 0.0;         ///< m/s, m/s, rad/s in base_link.
  double vx_var = 0.0, vy_var = 0.0, vyaw_var = 0.0;  ///< Their variances, > 0.
};

enum class ImuKind { kGyro, kAccel };

/// One gyro (rad/s) or accelerometer (m/s^2, specific force) sample in the IMU's optical frame.
struct ImuSample {
  double t = 0.0;
  ImuKind kind = ImuKind::kGyro;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
};

/// Ground-truth body-frame motion of base_link (simulated datasets only).
struct BodyTwist {
  double t = 0.0;
  double vx = 0.0, vy = 0.0;   ///< Linear velocity in base_link, m/s.
  double wz = 0.0;             ///< Yaw rate, rad/s.
  double ax = 0.0, ay = 0.0;   ///< Linear acceleration of base_link expressed in base_link, m/s^2 (no gravity).
};

struct Dataset {
  Calibration calibration;
  Trajectory groundtruth;               ///< Empty for real recordings.
  std::vector<BodyTwist> groundtruth_twist;
  std::vector<IpsFix> ips;
  std::vector<IpsRange> ips_ranges;
  std::vector<IpsHeading> ips_heading;  ///< Empty without paired beacons.
  std::vector<WheelTicks> wheels;
  std::vector<WheelSpeeds> wheel_speeds;  ///< The wheels as speeds (wheels.input: speeds).
  std::vector<TwistSample> body_twist;    ///< The wheels as a body twist (wheels.input: twist).
  std::vector<ImuSample> imu;
  Trajectory visual_odometry;           ///< Optional relative pose source (vo.tum), base_link poses.
  /// Stamps of visual_odometry poses that follow a tracking loss (from vo.csv): a relative-pose
  /// chain restarts at each, so fusion takes no motion across the loss.
  std::vector<double> visual_odometry_chain_starts;
};

/// How the wheels' motion is given.
enum class WheelInput {
  kTicks,   ///< wheels.csv: cumulative encoder ticks.
  kSpeeds,  ///< wheel_speeds.csv: left and right wheel speeds with variances.
  kTwist,   ///< body_twist.csv: vx, vy, vyaw with variances.
};
/// The file a wheel input is read from.
const char* wheel_input_file(WheelInput w);

/// Which files to read. Sensor files that are asked for but missing are an error naming them.
struct DatasetReadOptions {
  bool groundtruth = true;   ///< Read groundtruth.txt and groundtruth_twist.csv when present.
  bool ranges = true;        ///< Read ips_ranges.csv when present.
  bool require_ranges = false;  ///< ips_ranges.csv must exist (the IPS fused as raw ranges).
  bool ips = true;           ///< Read ips.csv (required).
  bool wheels = true;        ///< Read the wheel input (required).
  WheelInput wheel_input = WheelInput::kTicks;
  bool imu = true;           ///< Read imu.csv (required).
  /// Appended to the error for a missing sensor file, given the sensor ("ips", "wheels", "imu"):
  /// how to go on without it.
  std::function<std::string(const std::string&)> missing_hint;
};

Dataset read_dataset(const std::string& dir, const DatasetReadOptions& opt = {});
void write_dataset(const std::string& dir, const Dataset& d);

// Per-file readers and writers (used by the dataset functions and by tests).
std::vector<IpsFix> read_ips(const std::string& path);
std::vector<IpsRange> read_ips_ranges(const std::string& path);
std::vector<IpsHeading> read_ips_heading(const std::string& path);
std::string format_ips_heading(const std::vector<IpsHeading>& v);
/// Reads wheels.csv. With counter_bits > 0 the file holds raw counters that wrap at 2^bits: each
/// must lie in [0, 2^bits), and they are unwrapped into cumulative counts (from the first
/// value) by taking each step as the signed difference modulo 2^bits, so a step must stay within
/// +-2^(bits-1) ticks (16 bits: 32,767 ticks, 12.7 wheel turns per sample here).
std::vector<WheelTicks> read_wheels(const std::string& path, int counter_bits = 0);
std::vector<ImuSample> read_imu(const std::string& path);
std::vector<WheelSpeeds> read_wheel_speeds(const std::string& path);
std::vector<TwistSample> read_body_twist(const std::string& path);
std::string format_wheel_speeds(const std::vector<WheelSpeeds>& v);
std::string format_body_twist(const std::vector<TwistSample>& v);
std::vector<BodyTwist> read_twist(const std::string& path);
std::string format_ips(const std::vector<IpsFix>& v);
std::string format_ips_ranges(const std::vector<IpsRange>& v);
/// wheels.csv text; with counter_bits > 0 the cumulative counts are written as the raw counters a
/// counter of that width holds (the counts modulo 2^bits).
std::string format_wheels(const std::vector<WheelTicks>& v, int counter_bits = 0);
std::string format_imu(const std::vector<ImuSample>& v);
std::string format_twist(const std::vector<BodyTwist>& v);

}  // namespace fusionmap
