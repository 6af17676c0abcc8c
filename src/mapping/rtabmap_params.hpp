#pragma once
// Parameters for users of the real RTAB-Map (rtabmap_ros), so that it runs synchronised with
// fusionmap's fused odometry as the paper's proposed method does: detection at the fused rate,
// short-term memory sized in seconds rather than nodes, the node-creation thresholds of our
// mapper, and the odometry taken from the topic so that its twist covariance weights the links.
#include <string>

#include "mapping/mapper_options.hpp"

namespace fusionmap::mapping {

struct RtabmapParamsInput {
  double odom_rate_hz = 10.0;        ///< The fused odometry's output rate (the fusion config's frequency).
  std::string rate_source;           ///< Where the rate came from, for the file's comments.
  std::string base_link_frame = "base_link";
  std::string odom_frame = "odom";
  MapperOptions mapper;              ///< Node thresholds and short-term memory (config/mapper.yaml).
};

/// Rtabmap/DetectionRate = the rate; Mem/STMSize = round(graph.stm_seconds x rate), at least 1
/// (RTAB-Map counts nodes: its default 10 at 1 Hz is 10 s); RGBD/LinearUpdate and
/// RGBD/AngularUpdate from the mapper's node thresholds.
int stm_size(const RtabmapParamsInput& in);

/// The parameters as a rosparam YAML file for the rtabmap node, every line commented.
std::string rtabmap_params_yaml(const RtabmapParamsInput& in);

}  // namespace fusionmap::mapping
