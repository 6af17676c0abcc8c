#pragma once
// robot_localization's node parameters that fusionmap_node accepts without honouring them (fully):
// each with the value at which fusionmap behaves as robot_localization does, and what differs
// otherwise. A robot_localization user's file loads unchanged; the differences are warnings, not
// errors. docs/ros_node.md (migration) lists every key.
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace fusionmap::fusion {

struct RlKeyInfo {
  const char* key;
  /// The value at which nothing differs ("true", "false", "0", "ekf"); empty: never a warning;
  /// "*": a warning whatever the value.
  const char* neutral;
  /// What fusionmap does instead, for the warning.
  const char* differs;
};

/// The node-level keys of the table (not per source).
const std::vector<RlKeyInfo>& rl_unhonoured_keys();

/// Per-source keys: the suffix after "odom0_", "imu0_"...
const std::vector<RlKeyInfo>& rl_unhonoured_source_keys();

/// Whether `value` (a scalar parameter) means the same as the table's `neutral`: booleans and
/// numbers by value, anything else as text.
bool rl_same_value(const YAML::Node& value, const std::string& neutral);

}  // namespace fusionmap::fusion
