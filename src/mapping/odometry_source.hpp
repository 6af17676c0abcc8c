#pragma once
// The odometry the mapper is given (the fused trajectory from `fusionmap fuse`, or `vo.tum`):
// base_link poses over time, interpolated to an image's stamp.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "io/trajectory.hpp"

namespace fusionmap::mapping {

/// The filter's covariance of (x, y, yaw) at a stamp, from the diagnostics CSV of `fusionmap fuse`.
struct StampedCovariance {
  double t = 0.0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  ///< x, y, yaw; the yaw cross terms are not in the CSV (0).
  /// The motion since the previous row (x, y, yaw in the previous pose's frame), from the
  /// filter's cross-covariance: the rel_cov_* columns, on the rows whose rel_ok is 1.
  bool has_relative = false;
  Eigen::Matrix3d rel_cov = Eigen::Matrix3d::Zero();
};

/// Reads t_s, std_x_m, std_y_m, std_yaw_rad and cov_x_y_m2 by name, and the six rel_cov_*
/// columns when the header has them all. A missing column, a bad number
/// or a stamp that does not increase is an Error naming the file and line; `required` false turns
/// a file without those columns into an empty result instead (vo.csv beside vo.tum has others).
std::vector<StampedCovariance> read_odometry_covariance(const std::string& path, bool required);

class OdometrySource {
 public:
  /// `poses` must have strictly increasing stamps (an Error naming `name` otherwise) and at least 2.
  OdometrySource(Trajectory poses, std::string name);

  /// The pose at t: linear in position, slerp in rotation, between the poses around t. None when
  /// t is outside the trajectory or the nearest pose is farther than `max_gap_s`.
  std::optional<Eigen::Isometry3d> pose_at(double t, double max_gap_s) const;

  /// A live odometry's next pose (and its covariance, when it has one): the stamp must be after
  /// the last pose's (an Error naming the source otherwise). The rate is measured again over the
  /// latest 50 poses.
  void append(const StampedPose& p, const Eigen::Matrix3d* covariance);

  /// Attaches the filter's covariances (stamps need not match the poses').
  void set_covariances(std::vector<StampedCovariance> c) { cov_ = std::move(c); }
  bool has_covariance() const { return !cov_.empty(); }
  const std::vector<StampedCovariance>& covariances() const { return cov_; }
  /// The covariance at the stamp nearest t (has_covariance() must hold).
  Eigen::Matrix3d covariance_at(double t) const;
  /// Some covariance rows have their relative-motion covariance.
  bool has_relative_covariance() const;
  /// The covariance of the motion from ta to tb (x, y, yaw of the pose at tb in the pose at ta):
  /// the rows' relative-motion covariances over (ta, tb], a row only partly covered taking that
  /// fraction of its own, carried into ta's frame and summed. Summing takes the rows' motions as
  /// independent, which neighbouring filter steps nearly are. None without the columns, outside
  /// the rows, or when a row covered has none (rel_ok 0).
  std::optional<Eigen::Matrix3d> relative_covariance(double ta, double tb) const;

  /// The odometry's rate: 1 / the median stamp difference, Hz.
  double measured_rate_hz() const { return rate_hz_; }
  const Trajectory& poses() const { return poses_; }
  const std::string& name() const { return name_; }

 private:
  Trajectory poses_;
  std::vector<StampedCovariance> cov_;
  std::string name_;
  double rate_hz_ = 0.0;
};

}  // namespace fusionmap::mapping
