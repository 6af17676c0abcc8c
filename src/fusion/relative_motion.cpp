#include "fusion/relative_motion.hpp"

#include <cmath>

namespace fusionmap::fusion {

void relative_pose_jacobians(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Matrix3d& J_a,
                             Eigen::Matrix3d& J_b) {
  // between(a, b) = (R(-yaw_a) (p_b - p_a), yaw_b - yaw_a).
  const double c = std::cos(a.z()), s = std::sin(a.z());
  const double dx = b.x() - a.x(), dy = b.y() - a.y();
  J_a << -c, -s, -s * dx + c * dy,  //
      s, -c, -c * dx - s * dy,      //
      0, 0, -1;
  J_b << c, s, 0,  //
      -s, c, 0,    //
      0, 0, 1;
}

Eigen::Matrix3d relative_pose_covariance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Matrix3d& P_a,
                                         const Eigen::Matrix3d& P_b, const Eigen::Matrix3d& C_ab) {
  Eigen::Matrix3d J_a, J_b;
  relative_pose_jacobians(a, b, J_a, J_b);
  const Eigen::Matrix3d cross = J_a * C_ab * J_b.transpose();
  Eigen::Matrix3d S = J_a * P_a * J_a.transpose() + J_b * P_b * J_b.transpose() + cross + cross.transpose();
  return 0.5 * (S + S.transpose());
}

}  // namespace fusionmap::fusion
