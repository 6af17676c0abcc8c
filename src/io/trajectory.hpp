#pragma once
// A stamped 3D trajectory: the pose of a body frame (base_link, or a camera) in a fixed frame
// (map or odom) over time.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace fusionmap {

struct StampedPose {
  double t = 0.0;  ///< Time, s: as in the file, or since an origin the reader was given (StampOptions).
  Eigen::Vector3d p = Eigen::Vector3d::Zero();         ///< Position of the body in the fixed frame, m.
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();  ///< Orientation of the body in the fixed frame.

  Eigen::Isometry3d T() const {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q.toRotationMatrix();
    T.translation() = p;
    return T;
  }
  /// The pose T at time t (its rotation as a normalised quaternion).
  static StampedPose at(double t, const Eigen::Isometry3d& T) {
    StampedPose s;
    s.t = t;
    s.p = T.translation();
    s.q = Eigen::Quaterniond(T.linear()).normalized();
    return s;
  }
};

using Trajectory = std::vector<StampedPose>;

}  // namespace fusionmap
