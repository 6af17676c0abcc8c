#pragma once
// The map's pose graph, optimised with Ceres. The robot is planar, so each node has x, y, yaw
// (base_link in map) and each link a measured relative pose (x, y, yaw of `to` in `from`) with a
// 3x3 information matrix. Odometry links are squared errors; loop and proximity links go through
// a robust (Cauchy) loss. After optimising, a loop link whose error is more than
// `max_error_sigmas` of its own standard deviation is taken as wrong (RTAB-Map's
// RGBD/OptimizeMaxError idea), removed and counted, and the graph is optimised again.
#include <Eigen/Core>
#include <vector>

namespace fusionmap::mapping {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

enum class LinkType { kOdometry, kLoop, kProximity };
const char* link_type_name(LinkType t);

struct Link {
  int from = 0, to = 0;  ///< Node indices.
  LinkType type = LinkType::kOdometry;
  Pose2 measured;        ///< Pose of `to` in `from`.
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();  ///< Inverse covariance of (x, y, yaw).
};

/// An absolute prior on a node: the fused odometry's own pose and covariance (x, y, yaw).
struct Prior {
  int node = 0;
  Pose2 pose;
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

struct GraphOptions {
  double loop_loss_scale = 3.0;   ///< Cauchy loss scale of loop links, in sigmas of the link.
  double max_error_sigmas = 3.0;  ///< A loop link worse than this after optimising is rejected.
  int max_iterations = 100;
  /// Without priors, nodes held where they are besides the first: the first node of each part of
  /// the graph that no link joins to the first (a map's sessions before a loop joins them).
  std::vector<int> fixed_nodes;
};

struct GraphResult {
  std::vector<Pose2> poses;
  int rejected_links = 0;         ///< Loop / proximity links removed as wrong.
  std::vector<int> rejected;      ///< Their indices in the input.
  int iterations = 0;
  bool converged = false;
};

/// The relative pose of b in a, and its inverse composition.
Pose2 between(const Pose2& a, const Pose2& b);
Pose2 compose(const Pose2& a, const Pose2& a_to_b);

/// Optimises; without priors the first pose is held fixed, with them they anchor the map.
GraphResult optimize_graph(std::vector<Pose2> initial, const std::vector<Link>& links, const GraphOptions& opt,
                           const std::vector<Prior>& priors = {});

/// A link's error in sigmas, sqrt(r^T I r), at the given poses.
double link_error_sigmas(const std::vector<Pose2>& poses, const Link& link);

}  // namespace fusionmap::mapping
