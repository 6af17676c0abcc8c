#include "fusion/rl_keys.hpp"

#include <cstdlib>

namespace fusionmap::fusion {

const std::vector<RlKeyInfo>& rl_unhonoured_keys() {
  static const std::vector<RlKeyInfo> keys = {
      {"print_diagnostics", "", ""},  // /diagnostics is always published (docs/ros_node.md).
      {"debug", "false", "no debug file is written"},
      {"debug_out_file", "", ""},
      {"transform_time_offset", "0", "the TF is stamped at the estimate's time, not future-dated"},
      {"transform_timeout", "0", "mountings come from /tf_static and the parameters; tf is never waited for"},
      {"smooth_lagged_data", "true",
       "a late measurement is always fused in its place (rolling back and replaying) within history_length; "
       "robot_localization without smoothing drops it"},
      {"permit_corrected_publication", "false", "an estimate is never published again for the same or an earlier time"},
      {"disabled_at_startup", "false", "the node always starts enabled; there is no enable service"},
      {"publish_acceleration", "false", "/accel/filtered is not published"},
      {"dynamic_process_noise_covariance", "false", "the process noise is not scaled with the velocity"},
      {"use_control", "false",
       "the control input is not used: cmd_vel is not subscribed and the prediction is the constant-velocity model, "
       "as robot_localization's without control (stamped_control, control_timeout, control_config, the acceleration "
       "and deceleration limits and gains have no effect)"},
      {"stamped_control", "", ""},
      {"control_timeout", "", ""},
      {"control_config", "", ""},
      {"acceleration_limits", "", ""},
      {"deceleration_limits", "", ""},
      {"acceleration_gains", "", ""},
      {"deceleration_gains", "", ""},
      {"silent_tf_failure", "", ""},
      {"tf_prefix", "", ""},
      {"filter_type", "ekf", "fusionmap runs an extended Kalman filter"},
      {"alpha", "*", "fusionmap runs an extended Kalman filter: the UKF's parameters have no effect"},
      {"kappa", "*", "fusionmap runs an extended Kalman filter: the UKF's parameters have no effect"},
      {"beta", "*", "fusionmap runs an extended Kalman filter: the UKF's parameters have no effect"},
      // Keys that launch files and robot_localization's own test files set beside the filter's.
      {"clear_params", "", ""},
      {"use_sim_time", "", ""},
      // fusionmap_node's engine choice (fusion/live_fusion.hpp): robot_localization is this one.
      {"engine", "robot_localization", "only engine: planar changes what fusionmap_node runs"},
  };
  return keys;
}

const std::vector<RlKeyInfo>& rl_unhonoured_source_keys() {
  static const std::vector<RlKeyInfo> keys = {
      {"pose_use_child_frame", "false", "a pose is always taken as the sensor's, placed by its mounting"},
  };
  return keys;
}

bool rl_same_value(const YAML::Node& value, const std::string& neutral) {
  if (neutral == "*" || !value.IsScalar()) return false;
  const std::string& text = value.Scalar();
  if (neutral == "true" || neutral == "false") {
    bool b = false;
    if (!YAML::convert<bool>::decode(value, b)) return false;
    return b == (neutral == "true");
  }
  char* end = nullptr;
  const double n = std::strtod(neutral.c_str(), &end);
  if (end != neutral.c_str() && *end == '\0') {
    char* vend = nullptr;
    const double v = std::strtod(text.c_str(), &vend);
    return vend != text.c_str() && *vend == '\0' && v == n;
  }
  return text == neutral;
}

}  // namespace fusionmap::fusion
