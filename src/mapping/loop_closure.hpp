#pragma once
// Links between nodes that are not neighbours in time: proximity detection (nodes near the new
// one in space, by the odometry, and not in short-term memory) and geometric verification of a
// candidate by PnP RANSAC on the two nodes' ORB features, reusing the VO's matching and PnP.
// Appearance-based candidates come from mapping/vocabulary.hpp and are verified the same way.
#include <Eigen/Geometry>
#include <vector>

#include "io/calibration.hpp"
#include "mapping/mapper_options.hpp"
#include "mapping/pose_graph.hpp"
#include "vo/features.hpp"
#include "vo/vo_options.hpp"

namespace fusionmap::mapping {

Pose2 planar(const Eigen::Isometry3d& T);

/// Indices of the nodes (poses[0 .. newest-1], stamps t) that are candidates for the newest:
/// older than the short-term memory, within the radius and angle; nearest first, at most
/// max_candidates.
std::vector<int> proximity_candidates(const std::vector<Pose2>& poses, const std::vector<double>& t, int newest,
                                      const GraphLinkOptions& opt);

struct Verification {
  bool ok = false;
  int matches = 0, inliers = 0;
  Pose2 measured;  ///< Pose of the new node's base_link in the old one's.
  /// Covariance of `measured` (x, y, yaw): graph.loop_weights' model (registration or fixed).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d pnp_covariance = Eigen::Matrix3d::Zero();          ///< PnP's own share.
  Eigen::Matrix3d calibration_covariance = Eigen::Matrix3d::Zero();  ///< The camera calibration's share.
};

/// Matches the new node's keypoints to the old node's 3D points, solves PnP, and weights the
/// link as `g` says (graph.loop_weights).
Verification verify_link(const FrameFeatures& old_node, const FrameFeatures& new_node, const CameraIntrinsics& K,
                         const Eigen::Isometry3d& T_base_camera, const VoOptions& vo, const GraphLinkOptions& g);

/// The covariance of a link measured by registration: PnP's covariance of the camera motion
/// T_new_old_camera (its rotation vector and translation, `cov_params`) carried to the planar
/// base_link motion, plus the camera calibration's error (graph.calibration_*): the mounting's
/// rotation and translation and a scale of the camera's translation (focal length, depth scale),
/// carried the same way. Both by central differences. The calibration error is the same on every
/// link (a bias, not noise); counting it per link as noise keeps links from claiming more than
/// the calibration allows. Its share grows with the motion between the two views and vanishes
/// when they coincide.
void registration_covariance(const Eigen::Isometry3d& T_new_old_camera, const Eigen::Matrix<double, 6, 6>& cov_params,
                             const Eigen::Isometry3d& T_base_camera, const GraphLinkOptions& g, Eigen::Matrix3d& pnp,
                             Eigen::Matrix3d& calibration);

}  // namespace fusionmap::mapping
