#pragma once
// A measurement as the filter consumes it: a value vector, its covariance, and which model
// predicts it. Sensor-specific conversion (ticks to twist, IMU frame to base_link, latency) is
// done before, in preprocess.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>

#include "fusion/state.hpp"

namespace fusionmap::fusion {

enum class MeasKind {
  kDirect,       ///< Components observe state variables directly (index[] gives which).
  kWheelTwist,   ///< Wheel encoder twist: like kDirect, but vx and vyaw read (1 + slip |vyaw|) times the state's.
  kIpsPosition,  ///< Mobile-beacon position x, y in the world: p + R(yaw) lever.
  kRange,        ///< Distance from the mobile beacon to one stationary beacon (tight coupling).
  kGyroZ,        ///< Gyro yaw rate in base_link: vyaw + gyro bias.
  kAccelXY,      ///< Accelerometer x, y in base_link (gravity removed): a + centripetal at the lever arm.
  /// Accelerometer with gravity still in it (3D state; an IMU message without orientation):
  /// the components `index[]` picks of a + R(roll, pitch, yaw)^T (0, 0, g), the specific force in
  /// base_link. Gravity comes off through the filter's own roll and pitch, taken as known (the
  /// Jacobian has the acceleration columns only), as robot_localization does. g is in `gravity_mps2`.
  kAccelGravity,
  /// Not a sensor reading: the health monitor's re-localisation (fusion/health.hpp). For each
  /// component j, state index[j] is set to z[j] (NaN keeps its value) with variance R(j, j), its
  /// cross terms zeroed. It goes through the engine's history like a measurement, so a late
  /// arrival replays it in place; it counts in FusionEngine::resets(), not in any sensor's stats.
  kReset,
};

/// A heavy-tailed error model for a measurement, applied inside the gate: beyond `loss_scale`
/// sigmas (Mahalanobis) the measurement's R is inflated by 1 / w(d), the M-estimator's weight
/// (iteratively reweighted least squares in one step). Huber: w = k / d (an L1 tail); Cauchy:
/// w = 1 / (1 + (d / k)^2), which all but ignores far outliers. The NIS reported stays the
/// Gaussian one, so the gate, the health checks and the heading hypotheses see the real misfit.
enum class RobustLoss : uint8_t { kNone, kHuber, kCauchy };

struct Measurement {
  double t = 0.0;           ///< Time the measurement refers to (latency compensated), s.
  double t_arrival = 0.0;   ///< Time it reached the filter, s (>= t).
  int sensor = 0;           ///< Index of the sensor in the fusion configuration.
  int channel = 0;          ///< Sub-stream of a sensor (the beacon address of a range); 0 otherwise.
  uint64_t seq = 0;         ///< Per-sensor sequence number (orders equal stamps deterministically).
  MeasKind kind = MeasKind::kDirect;
  MeasVec z;                ///< Measured values.
  MeasMat R;                ///< Their covariance.
  std::array<int, kMaxMeasDim> index{};  ///< kDirect: the state index of each component.
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();   ///< Sensor position in base_link (IPS, range, accel), m.
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  ///< kRange: the stationary beacon in the world, m.
  double gravity_mps2 = 0.0;  ///< kAccelGravity: gravitational acceleration, m/s^2.
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 0.0;    ///< The robust loss's k, sigmas.
  /// This measurement's own Mahalanobis gate, sigmas, in place of its sensor's (NaN: the
  /// sensor's). robot_localization gates an odometry message's pose and twist parts, and an
  /// IMU's orientation, rates and acceleration, each with its own threshold.
  double rejection_threshold = std::numeric_limits<double>::quiet_NaN();
};

/// The robust loss's weight in (0, 1] at Mahalanobis distance d.
inline double robust_weight(RobustLoss loss, double k, double d) {
  switch (loss) {
    case RobustLoss::kHuber: return d <= k ? 1.0 : k / d;
    case RobustLoss::kCauchy: return 1.0 / (1.0 + (d / k) * (d / k));
    case RobustLoss::kNone: break;
  }
  return 1.0;
}

/// The filter's processing order: by time, sensor, channel, then sequence. Arrival order never matters.
inline bool process_before(const Measurement& a, const Measurement& b) {
  if (a.t != b.t) return a.t < b.t;
  if (a.sensor != b.sensor) return a.sensor < b.sensor;
  if (a.channel != b.channel) return a.channel < b.channel;
  return a.seq < b.seq;
}

/// Two measurements of the same stream at the same time: the later one is a duplicate.
inline bool same_stamp(const Measurement& a, const Measurement& b) {
  return a.t == b.t && a.sensor == b.sensor && a.channel == b.channel;
}

}  // namespace fusionmap::fusion
