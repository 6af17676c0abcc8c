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
};

/// Matches the new node's keypoints to the old node's 3D points and solves PnP.
Verification verify_link(const FrameFeatures& old_node, const FrameFeatures& new_node, const CameraIntrinsics& K,
                         const Eigen::Isometry3d& T_base_camera, const VoOptions& vo, int min_inliers);

}  // namespace fusionmap::mapping
