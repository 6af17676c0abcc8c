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
  bool publish_tf = true;           ///< Broadcast odom_frame -> base_link_frame with every published estimate.
  std::vector<int> queue_size;      ///< Per source (sensor order): the subscriber's queue length (default 10).
  std::vector<bool> nodelay;        ///< Per source: ask the publisher for TCP_NODELAY.
  /// robot_localization's predict_to_current_time: outputs predicted to the clock's time.
  bool predict_to_current_time = false;
  /// robot_localization's reset_on_time_jump (its default: false): restart both estimates when
  /// the clock goes back. On by default here: after a jump back every message is too old.
  bool reset_on_time_jump = true;
  /// fusionmap's: the furthest an output is predicted past the last measurement, s; beyond it the
  /// inputs are taken as stopped and nothing is published until they resume (.inf: for ever).
  double max_prediction_s = 2.0;
  /// fusionmap's: how long the input is held for a sensor that /tf_static has not placed yet,
  /// s of receipt time; then the identity applies, with a warning (0: do not wait).
  double mounting_wait_s = 1.0;
};

struct RlParams {
  BagFusionConfig fusion;
  NodeOptions node;
  /// Keys given with a value that fusionmap does not honour as robot_localization does, one line
  /// each ("use_control: the control input is not used: ..."), for the node's and fuse-bag's log.
  std::vector<std::string> warnings;
  /// robot_localization's defaults taken for keys not given (the covariances), one line each.
  std::vector<std::string> defaults;
};

/// robot_localization's process_noise_covariance when none is given (its diagonal).
const std::vector<double>& rl_default_process_noise();

/// A topic name as roscpp resolves it for a node subscribing through its public handle, as
/// robot_localization's does: "/a/b" stays, "~a" is the node's own ("/ns/node/a"), "a/b" is in the
/// node's namespace ("/ns/a/b"). `node` is the node's full name ("/ns/node"). Throws Error for a
/// name roscpp refuses.
std::string resolve_ros_name(const std::string& name, const std::string& node);

/// Reads robot_localization-named parameters: every key of robot_localization's ekf node is
/// accepted (two_d_mode, _differential, _relative, per-part rejection thresholds, full covariance
/// matrices; the keys it cannot honour, such as use_control, with a warning), topics are resolved
/// for the node `node` (resolve_ros_name), and missing covariances take robot_localization's
/// defaults. `where` names the parameters' origin in errors. Unknown keys and bad values are
/// ConfigErrors naming the key; all problems are reported at once (ConfigErrors for several).
RlParams read_rl_params(const YAML::Node& params, const std::string& where,
                        const std::string& node = "/fusionmap_node");

/// A parameter file for one node: `path` holds either the node's own keys (as
/// config/fusionmap_node_test2.yaml does) or, when `node` is given (e.g. "/fusionmap_node"), a dump
/// of several, with keys named "/fusionmap_node/frequency" (`roslaunch --dump-params`) or nested
/// by namespace (`rosparam dump /`), or a ROS 2 parameter file ("node: ros__parameters: ...",
/// the layout of robot_localization's own test files). Errors name the file and the key.
RlParams read_rl_params_file(const std::string& path, const std::string& node = "");
/// The parameters of `node` in a `roslaunch --dump-params` (flat full names), `rosparam dump`
/// (nested by namespace) or ROS 2 (`node: ros__parameters:`) file, as one nested map. Throws
/// ConfigError naming the file when it has none for the node.
YAML::Node node_params_of_dump(const YAML::Node& file, const std::string& path, const std::string& node);

}  // namespace fusionmap::fusion
