#pragma once
// Runs the planar fusion pipeline over a dataset: preprocess, feed the engine in arrival order
// (or in measurement-time order), sample the estimate at the output rate, optionally smooth.
#include <string>
#include <vector>

#include "fusion/config.hpp"
#include "fusion/engine.hpp"
#include "fusion/health.hpp"
#include "fusion/preprocess.hpp"
#include "fusion/sensor_set.hpp"
#include "io/dataset.hpp"
#include "io/trajectory.hpp"

namespace fusionmap::fusion {

struct RunOptions {
  bool smooth = false;          ///< Also compute the RTS-smoothed trajectory.
  bool arrival_order = true;    ///< Feed measurements as they arrive (late IPS fixes roll back); false = sorted by time.
  bool keep_decisions = false;  ///< Keep the final accept/reject decision of every measurement.
  /// Also give each output the covariance of its motion since the previous output (FusedSample::
  /// rel_cov), from the filter's cross-covariance (and the smoother's lag-one covariance when
  /// smoothing). Keeps the predict records, as smoothing does.
  bool relative_motion = false;
};

using PlanarVec = Vec<PlanarState::kDim>;
using PlanarMat = Mat<PlanarState::kDim>;

struct FusedSample {
  double t = 0.0;
  PlanarVec x = PlanarVec::Zero();
  PlanarMat P = PlanarMat::Identity();
  unsigned timed_out = 0;  ///< Bit s set: sensor s had no data for its timeout_s; bit kSensorCount: none at all.
  std::vector<long> accepted;  ///< Per-sensor cumulative accepted counts at this time.
  std::vector<long> rejected;  ///< Per-sensor cumulative rejected counts (gate + other).
  bool healthy = true;  ///< The health checks passed at this time (fusion/health.hpp).
  int hypothesis = 0;  ///< The heading hypothesis that gave this sample (fusion/heading_hypotheses.hpp).
  /// With RunOptions::relative_motion: the covariance of this pose in the previous output's
  /// frame (x, y, yaw of between(previous, this)). Not on the first output, nor where either
  /// sample came from a heading hypothesis that lost (its motion is not the final filter's).
  bool has_relative = false;
  Eigen::Matrix3d rel_cov = Eigen::Matrix3d::Zero();
};

struct FusionRun {
  std::vector<FusedSample> filtered;   ///< At the output rate (or every measurement).
  std::vector<FusedSample> smoothed;   ///< Same times, when RunOptions::smooth.
  std::vector<SensorStats> stats;
  /// Final decisions [sensor][seq] when RunOptions::keep_decisions. IPS seq counts valid fixes in file order.
  std::vector<std::vector<CorrectResult>> decisions;
  PreprocessReport preprocess;
  SensorSet sensors;           ///< What was fused, and what was only predicted.
  long measurements = 0;       ///< Measurements fed to the engine.
  long before_init = 0;        ///< Measurements older than the initialisation, skipped.
  double t_init = 0.0;
  std::string start;           ///< How the filter started, for the log.
  std::string range_mixture;   ///< The fitted range error mixture at the end (when enabled), for the log.
  double range_scale = 1.0;    ///< The online range scale at the end (ips.online_scale; 1 when off).
  std::string range_scale_note;  ///< The same, for the log.
  std::string process_noise_note;  ///< What the data changed in the process noise (no gyro), for the log.
  HealthReport health;
  /// Heading acquisition (fusion/heading_hypotheses.hpp): the hypotheses still running at the
  /// end, when one was left (-1: never), and which start heading won (0 = the configured one).
  int heading_hypotheses_left = 1;
  double heading_decided_at = 0.0;
  int heading_hypothesis = 0;
  double wall_time_s = 0.0;    ///< Time the engine took (preprocess excluded), s.
};

/// Throws Error when the data cannot initialise the filter (no valid IPS fix, no measurements).
FusionRun run_fusion(const Dataset& d, const FusionConfig& cfg, const RunOptions& opt = {});

Trajectory to_trajectory(const std::vector<FusedSample>& s);
/// The diagnostics CSV: state, standard deviations, x-y covariance, timeout flags, counts, and
/// (when any sample has it) rel_ok and the relative-motion covariance's six entries (zero when
/// rel_ok is 0).
std::string format_diagnostics(const std::vector<FusedSample>& s);

}  // namespace fusionmap::fusion
