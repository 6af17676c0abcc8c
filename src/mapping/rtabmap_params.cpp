#include "mapping/rtabmap_params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap::mapping {

int stm_size(const RtabmapParamsInput& in) {
  return std::max(1, static_cast<int>(std::lround(in.mapper.graph.stm_seconds * in.odom_rate_hz)));
}

std::string rtabmap_params_yaml(const RtabmapParamsInput& in) {
  if (!(in.odom_rate_hz > 0) || !std::isfinite(in.odom_rate_hz)) {
    throw Error("rtabmap-params: the odometry rate must be > 0 Hz (the fusion config's frequency is 0: one output per "
                "measurement; pass --odom-rate)");
  }
  const NodeOptions& n = in.mapper.nodes;
  std::string s;
  s += "# rtabmap_ros parameters for fusionmap's fused odometry (written by fusionmap rtabmap-params).\n";
  s += fmt::format("# Odometry rate {} Hz, from {}.\n", in.odom_rate_hz, in.rate_source);
  s += "# Load into the rtabmap node: <rosparam command=\"load\" file=\"this file\"/>, and remap its odom topic to\n";
  s += "# /odometry/filtered (docs/rtabmap.md).\n";
  s += fmt::format("frame_id: {}\n", in.base_link_frame);
  s += "# Empty: rtabmap takes the odometry from the odom topic, not from TF, and weights each link by the\n";
  s += "# message's twist covariance. Set it to the odom frame (" + in.odom_frame + ") to use TF instead: the\n";
  s += "# links then get odom_tf_linear_variance and odom_tf_angular_variance, not the filter's covariance.\n";
  s += "odom_frame_id: \"\"\n";
  s += "subscribe_depth: true\n";
  s += "approx_sync: true\n";
  s += "# The paper's proposed method: detection (and map update) synchronised to the fused rate.\n";
  s += fmt::format("Rtabmap/DetectionRate: \"{}\"\n", in.odom_rate_hz);
  s += fmt::format("# Short-term memory in nodes: {} s (graph.stm_seconds) at {} Hz. RTAB-Map's default, 10 nodes at\n",
                   in.mapper.graph.stm_seconds, in.odom_rate_hz);
  s += "# 1 Hz, would hold only 1 s of a 10 Hz run.\n";
  s += fmt::format("Mem/STMSize: \"{}\"\n", stm_size(in));
  s += "# A node only after this much motion (our mapper's nodes.linear_update_m / angular_update_rad).\n";
  s += fmt::format("RGBD/LinearUpdate: \"{}\"\n", n.linear_update_m);
  s += fmt::format("RGBD/AngularUpdate: \"{}\"\n", n.angular_update_rad);
  return s;
}

}  // namespace fusionmap::mapping
