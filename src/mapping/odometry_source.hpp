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
};

/// Reads t_s, std_x_m, std_y_m, std_yaw_rad and cov_x_y_m2 by name. A missing column, a bad number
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

  /// Attaches the filter's covariances (stamps need not match the poses').
  void set_covariances(std::vector<StampedCovariance> c) { cov_ = std::move(c); }
  bool has_covariance() const { return !cov_.empty(); }
  /// The covariance at the stamp nearest t (has_covariance() must hold).
  Eigen::Matrix3d covariance_at(double t) const;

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
