#pragma once
// The odometry the mapper is given (the fused trajectory from `fusionmap fuse`, or `vo.tum`):
// base_link poses over time, interpolated to an image's stamp.
#include <optional>
#include <string>

#include "io/trajectory.hpp"

namespace fusionmap::mapping {

class OdometrySource {
 public:
  /// `poses` must have strictly increasing stamps (an Error naming `name` otherwise) and at least 2.
  OdometrySource(Trajectory poses, std::string name);

  /// The pose at t: linear in position, slerp in rotation, between the poses around t. None when
  /// t is outside the trajectory or the nearest pose is farther than `max_gap_s`.
  std::optional<Eigen::Isometry3d> pose_at(double t, double max_gap_s) const;

  /// The odometry's rate: 1 / the median stamp difference, Hz.
  double measured_rate_hz() const { return rate_hz_; }
  const Trajectory& poses() const { return poses_; }
  const std::string& name() const { return name_; }

 private:
  Trajectory poses_;
  std::string name_;
  double rate_hz_ = 0.0;
};

}  // namespace fusionmap::mapping
