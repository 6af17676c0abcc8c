#pragma once
// The planar pipeline's sensor samples into measurements one at a time, for live input: the same
// per-sample conversions as make_measurements (fusion/preprocess.hpp), with the two steps that
// need data after a sample held until it has come:
//   - the IMU's rest calibration (imu.calibrate_at_rest_s): every IMU sample is held until the
//     wheels have moved (or passed the rest window) and the IMU has covered it; then the biases are
//     computed from the held samples by the offline code, and the held samples go out;
//   - the accelerometer's lever-arm term (imu.angular_acceleration_window_s > 0): an accelerometer
//     sample is held until a gyro sample later than it has arrived.
// held_from() says from which stamp on measurements may still come out, so that a consumer that
// orders by time (fusion/live_planar.hpp) knows what it may release.
#include <limits>
#include <string>
#include <vector>

#include "fusion/config.hpp"
#include "fusion/measurement.hpp"
#include "fusion/preprocess.hpp"
#include "io/dataset.hpp"

namespace fusionmap::fusion {

class PlanarInputs {
 public:
  /// `cfg` finalised; `calibration`: the robot's (mountings, beacons), as a dataset's calibration.yaml.
  PlanarInputs(const FusionConfig& cfg, const Calibration& calibration);

  void ips_fix(const IpsFix& f, std::vector<Measurement>& out);
  void ips_heading(const IpsHeading& h, std::vector<Measurement>& out);
  /// The wheels as a body twist (a base controller's nav_msgs/Odometry).
  void body_twist(const TwistSample& s, std::vector<Measurement>& out);
  /// One gyro or accelerometer sample, in the IMU's frame.
  void imu(const ImuSample& s, std::vector<Measurement>& out);
  /// The end of the input: what is held goes out (the rest calibration decided on what came).
  void flush(std::vector<Measurement>& out);

  /// The earliest stamp of a measurement still to come out of what is held; +inf when none is.
  double held_from() const;
  const PreprocessReport& report() const { return rep_; }
  const Mounts& mounts() const { return mounts_; }

 private:
  void try_calibrate(bool at_end, std::vector<Measurement>& out);
  void emit_imu(const ImuSample& s, std::vector<Measurement>& out);
  void release_accel(std::vector<Measurement>& out, bool all);

  FusionConfig cfg_;
  PreprocessReport rep_;  ///< Before mounts_: resolving the mountings writes its notes.
  Mounts mounts_;
  uint64_t ips_seq_ = 0, heading_seq_ = 0, twist_seq_ = 0, gyro_seq_ = 0, accel_seq_ = 0;
  bool calibrating_ = false;
  Dataset rest_;                      ///< The wheels and IMU seen during the rest calibration.
  double last_gyro_t_ = -std::numeric_limits<double>::infinity();
  double last_imu_t_ = -std::numeric_limits<double>::infinity();
  std::vector<YawRateSample> yaw_rates_;  ///< For the accelerometer's lever-arm term.
  std::vector<ImuSample> accel_held_;     ///< Accelerometer samples waiting for a later gyro sample.
  bool lever_term_ = false;
};

}  // namespace fusionmap::fusion
