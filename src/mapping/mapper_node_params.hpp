#pragma once
// fusionmap_mapper_node's private parameters (config/fusionmap_mapper_node.yaml explains each),
// read and checked here so that the node stays thin: every problem at once, each naming its key.
#include <yaml-cpp/yaml.h>

#include <string>

#include "mapping/live_mapper.hpp"
#include "mapping/mapper_options.hpp"

namespace fusionmap::mapping {

struct MapperNodeParams {
  std::string rgb_topic = "camera/color/image_raw";                   ///< sensor_msgs/Image, colour.
  std::string depth_topic = "camera/aligned_depth_to_color/image_raw";  ///< Depth aligned to the colour camera.
  std::string camera_info_topic = "camera/color/camera_info";         ///< The colour camera's intrinsics.
  /// nav_msgs/Odometry the nodes take their poses from: the localization node's global estimate
  /// (map frame, with the IPS) by default; its pose covariance gives the priors.
  std::string odom_topic = "odometry/filtered_map";
  std::string calibration;      ///< calibration.yaml: the camera's mounting T_base_camera (required).
  std::string mapper_config;    ///< config/mapper.yaml form; empty: the defaults.
  std::string database;         ///< map.db written as it goes (continued when it exists); empty: none.
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_link_frame = "base_link";
  bool publish_tf = true;       ///< map -> odom: the graph's correction at its newest node (REP-105).
  double map_update_rate = 1.0; ///< /map, the cloud and the path, Hz.
  double tf_rate = 20.0;        ///< map -> odom is sent again at this rate, Hz (stamped now, as a correction).
  double sync_tolerance = 0.005;///< Colour and depth stamps pair within this, s.
  int queue_size = 10;          ///< Subscriber queue per topic.
  /// Localization against the map in `database` (which must exist; it is not written): no node
  /// is made; frames are registered to the map and map -> odom follows (LiveMapperOptions).
  bool localization = false;
  LiveMapperOptions live;       ///< odometry_wait, max_held_frames.
  MapperOptions mapper;         ///< From mapper_config.
};

/// Throws ConfigError / ConfigErrors naming each key; reads mapper_config when given.
MapperNodeParams read_mapper_node_params(const YAML::Node& params, const std::string& where);

}  // namespace fusionmap::mapping
