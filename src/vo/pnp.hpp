#pragma once
// Camera pose from 2D-3D correspondences: OpenCV's PnP RANSAC (AP3P hypotheses, EPnP on the
// consensus), Levenberg-Marquardt refinement on the inliers, and the covariance of the result from the
// refinement's Jacobian, sigma^2 (J^T J)^-1 with sigma^2 from the inlier residuals.
#include <Eigen/Geometry>
#include <vector>

#include "io/calibration.hpp"
#include "vo/features.hpp"

namespace fusionmap {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct PnpResult {
  bool ok = false;
  int inliers = 0;
  double rmse_px = 0.0;            ///< Reprojection RMS over the inliers, px.
  Vector6d params = Vector6d::Zero();   ///< (rotation vector, translation) of T_cur_kf, OpenCV's rvec / tvec.
  Matrix6d cov_params = Matrix6d::Zero();  ///< Covariance of params.
  std::vector<int> inlier_index;  ///< The correspondences of the final consensus.
};

/// Pose of the keyframe in the current camera (T_cur_kf) from keyframe points seen in the current image.
PnpResult solve_pnp(const Correspondences& c, const CameraIntrinsics& K, const VoOptions& opt);

/// T from (rotation vector, translation).
Eigen::Isometry3d pose_from_params(const Vector6d& params);
Vector6d params_from_pose(const Eigen::Isometry3d& T);

}  // namespace fusionmap
