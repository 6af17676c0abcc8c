#pragma once
// Turns a dataset's raw sensor files into filter measurements:
//  - IPS fixes: valid fixes only, stamped at receipt minus latency, with the lever arm;
//  - raw ranges (mode "ranges"): one measurement per heard beacon;
//  - paired-beacon headings (ips_heading.csv): yaw = heading - paired_axis_yaw_in_base_rad,
//    stamped at receipt minus latency;
//  - wheel ticks: (vx, vy = 0, vyaw) over each interval, stamped at the interval's midpoint, with
//    the sampling instants recovered from the arrival stamps (fusion/stamp_dejitter.hpp);
//  - IMU: gyro z and accel x, y rotated from the optical frame into base_link, biases removed
//    from an initial rest period when configured, and the yaw acceleration's lever-arm term
//    taken off the accelerometer (fusion/yaw_acceleration.hpp);
//  - visual odometry (optional): base_link poses, fused as absolute x, y, yaw or, differentially,
//    as the body twist between consecutive poses, stamped at their midpoint.
// Each skipped or repaired sample is counted in PreprocessReport.
#include <optional>
#include <string>
#include <vector>

#include "fusion/config.hpp"
#include "fusion/measurement.hpp"
#include "fusion/yaw_acceleration.hpp"
#include "io/dataset.hpp"

namespace fusionmap::fusion {

/// Sensor indices of the planar pipeline.
enum PlanarSensor : int { kSensorIps, kSensorWheels, kSensorGyro, kSensorAccel, kSensorVo, kSensorIpsHeading, kSensorCount };
inline const std::vector<std::string> kPlanarSensorNames{"ips", "wheels", "imu_gyro", "imu_accel", "vo", "ips_heading"};

struct PreprocessReport {
  long ips_invalid = 0;           ///< Fixes flagged "coordinates not valid" by the device: skipped.
  long ips_unknown_beacon = 0;    ///< Ranges to beacons missing from calibration.yaml: skipped.
  long ranges_not_heard = 0;      ///< Ranges flagged not available: skipped.
  long wheel_nonpositive_dt = 0;  ///< Wheel intervals with dt <= 0: skipped.
  double wheel_period_s = 0.0;    ///< The wheels' sample period found by the stamp de-jitter (0 = not used).
  long vo_chain_breaks = 0;       ///< Differential VO steps across a tracking loss: not fused.
  bool imu_calibrated = false;    ///< Biases were removed from the initial rest period.
  std::string imu_calibration_note;  ///< Why calibration was or was not done.
  Eigen::Vector3d gyro_bias_base = Eigen::Vector3d::Zero();   ///< Removed gyro bias, base_link, rad/s.
  Eigen::Vector3d accel_bias_base = Eigen::Vector3d::Zero();  ///< Removed accel bias, base_link, m/s^2.
  /// One line per mounted sensor: the transform used and whether it came from the config or calibration.yaml.
  std::vector<std::string> mounts;
};

/// The mounting the measurements are taken into base_link with: the config's T_base_sensor keys
/// where given, calibration.yaml's values otherwise.
struct Mounts {
  Eigen::Vector3d p_hedge_in_base = Eigen::Vector3d::Zero();
  Eigen::Isometry3d T_base_imu = Eigen::Isometry3d::Identity();
  double paired_axis_yaw_in_base_rad = 0.0;
};
Mounts resolve_mounts(const FusionConfig& cfg, const Calibration& c, std::vector<std::string>* notes = nullptr);

// One sample at a time: make_measurements is built of these, and so is the live front end
// (fusion/planar_inputs.hpp), so both read a sample the same way. Each sets the sensor's robust loss.

/// A valid fix: stamped at receipt less the latency (the time since emission when
/// ips.delay_from_data, else ips.delay_s) and ips.host_delay_s.
Measurement ips_fix_measurement(const IpsFix& f, const FusionConfig& cfg, const Mounts& mounts, uint64_t seq);
/// A paired-beacon heading: yaw = heading - the axis's yaw on the robot, stamped as a fix.
Measurement ips_heading_measurement(const IpsHeading& h, const FusionConfig& cfg, const Mounts& mounts, uint64_t seq);
/// The masked components (wheels.config) of (vx, vy, vyaw) with covariance C, at t.
void push_wheel_twist(const FusionConfig& cfg, double t, uint64_t seq, const Eigen::Vector3d& v, const Eigen::Matrix3d& C,
                      std::vector<Measurement>& out);
/// A body twist (wheels.input: twist) with its variances.
void push_body_twist(const TwistSample& s, const FusionConfig& cfg, uint64_t seq, std::vector<Measurement>& out);
/// A gyro or accelerometer sample into base_link, the biases in `rep` removed, and for the
/// accelerometer the yaw acceleration's lever-arm term from `yaw_rates` (the gyro's base_link yaw
/// rates up to at least s.t). Nothing when the imu config does not fuse that part.
std::optional<Measurement> imu_measurement(const ImuSample& s, const FusionConfig& cfg, const Mounts& mounts,
                                           const PreprocessReport& rep, const std::vector<YawRateSample>& yaw_rates,
                                           uint64_t seq);
/// The gyro and accel biases (base_link) from the initial rest: the mean from the first IMU sample
/// until the wheels (d's ticks, speeds or twist) first move, at most imu.calibrate_at_rest_s and
/// at least 0.25 s. `imu`: the IMU samples in time order. Sets rep's biases and note.
void calibrate_imu(const Dataset& d, const std::vector<ImuSample>& imu, const FusionConfig& cfg,
                   const Eigen::Matrix3d& R_base_imu, PreprocessReport& rep);

/// The dataset's wheel measurements (any wheels.input) as body-twist samples: their stamps, values
/// and variances, vy = 0 and its variance where the config does not measure it. What a live
/// front end must receive (as nav_msgs/Odometry) to fuse the wheels as make_measurements does.
std::vector<TwistSample> wheel_twists(const Dataset& d, const FusionConfig& cfg);

/// All measurements of a dataset, sorted by arrival time (ties by processing order).
std::vector<Measurement> make_measurements(const Dataset& d, const FusionConfig& cfg, PreprocessReport& report);

}  // namespace fusionmap::fusion
