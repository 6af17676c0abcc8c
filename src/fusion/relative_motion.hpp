#pragma once
// The relative motion between two planar poses and its covariance, from the poses' own
// covariances and their cross-covariance (fusion/smoother.hpp gives both for neighbouring
// outputs). This is what the mapper's odometry links need: differencing two absolute estimates
// whose heading is still being learned would add their absolute uncertainty twice, where the
// cross-covariance takes out what they share.
#include <Eigen/Core>

namespace fusionmap::fusion {

/// Covariance of b's pose in a's frame (x, y, yaw of between(a, b)). a and b are (x, y, yaw) in
/// the world; P_a, P_b their covariances and C_ab = Cov(e_a, e_b), a's error first.
Eigen::Matrix3d relative_pose_covariance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Matrix3d& P_a,
                                         const Eigen::Matrix3d& P_b, const Eigen::Matrix3d& C_ab);

/// The Jacobians of between(a, b) with respect to a and to b.
void relative_pose_jacobians(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Matrix3d& J_a,
                             Eigen::Matrix3d& J_b);

}  // namespace fusionmap::fusion
