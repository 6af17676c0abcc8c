#pragma once
// robot_localization's parameter names, read into the bag fusion config, so that a launch file or
// parameter file written for ekf_localization_node drives fusionmap_node (src/ros/) unchanged
// where the two mean the same. ROS-free: the node hands over its private parameters as a YAML map
// (the layout `rosparam dump` writes). docs/ros_node.md lists every key.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "fusion/bag_fusion.hpp"

namespace fusionmap::fusion {

/// What the node needs besides the filter: frames, publishing and subscriptions.
struct NodeOptions {
  std::string odom_frame = "odom";  ///< The published pose's frame, the parent of base_link (REP-105).
  std::string map_frame = "map";    ///< Read for robot_localization's launch files; world_frame must be odom_frame.
  bool publish_tf = true;           ///< Broadcast odom_frame -> base_link_frame with every published estimate.
  std::vector<int> queue_size;      ///< Per source (sensor order): the subscriber's queue length (default 10).
  std::vector<bool> nodelay;        ///< Per source: ask the publisher for TCP_NODELAY.
};

struct RlParams {
  BagFusionConfig fusion;
  NodeOptions node;
  /// robot_localization keys that were given and have no effect here (reported by the node).
  std::vector<std::string> ignored;
};

/// Reads robot_localization-named parameters. `where` names their origin in errors (e.g. the
/// node's namespace). Unknown keys, unsupported options (two_d_mode, differential, relative,
/// use_control, a non-diagonal covariance, map-frame output) and bad values are ConfigErrors naming
/// the key.
RlParams read_rl_params(const YAML::Node& params, const std::string& where);

/// A parameter file for one node: `path` holds either the node's own keys (as
/// config/fusionmap_node_test2.yaml does) or, when `node` is given (e.g. "/fusionmap_node"), a dump
/// of several, with keys named "/fusionmap_node/frequency" (`roslaunch --dump-params`) or nested
/// by namespace (`rosparam dump /`). Errors name the file and the key.
RlParams read_rl_params_file(const std::string& path, const std::string& node = "");

}  // namespace fusionmap::fusion
