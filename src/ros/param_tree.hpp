#pragma once
// ROS parameters (XmlRpc values, as the master holds them) as a YAML tree, the layout that
// `rosparam dump` writes, so that the ROS-free reader (fusion/rl_params.hpp) checks them.
#include <XmlRpcValue.h>
#include <yaml-cpp/yaml.h>

namespace fusionmap::rosnode {

/// Throws fusionmap::Error for a value type YAML has no form for (base64, date-time).
YAML::Node to_yaml(XmlRpc::XmlRpcValue& value, const std::string& where);

}  // namespace fusionmap::rosnode
