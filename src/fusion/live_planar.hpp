#pragma once
// The planar pipeline of `fusionmap fuse` on live topics (fusionmap_node with `engine: planar`).
// The node reads the same fusion YAML and calibration.yaml as `fuse`, turns each message into the
// sample `fuse` reads from a dataset file (fusion/planar_inputs.hpp), and runs PlanarStream
// (fusion/planar_stream.hpp): the same start, heading hypotheses, gates, health checks and output
// grid. So its output at time t is `fuse --sorted`'s at t on the same data:
//   - measurements wait `output_lag` seconds of clock (and for what PlanarInputs still holds),
//     then go to the filter in measurement-time order: an IPS fix that arrives 0.1 s after its
//     time is in before the outputs after it are sampled;
//   - outputs fall on fuse's grid (1 / frequency) and are published as soon as they are final,
//     output_lag behind the clock;
//   - with the IPS (REP-105): a global estimate of every sensor gives map -> base_link, a local one
//     without the IPS gives the continuous odom -> base_link, and map -> odom joins them.
#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

namespace fusionmap::fusion {

/// The node's parameters in planar mode (the ROS parameters beside `engine: planar`).
struct PlanarNodeParams {
  std::string fusion_config;          ///< Path of the `fusionmap fuse` YAML (required).
  std::string calibration;            ///< Path of the robot's calibration.yaml: mountings, beacons (required).
  std::string wheels_topic = "odom";  ///< nav_msgs/Odometry or geometry_msgs/TwistWithCovarianceStamped, twist in base_link.
  std::string imu_topic;              ///< sensor_msgs/Imu carrying gyro and accelerometer (realsense2_camera unite_imu_method).
  std::string gyro_topic;             ///< Or the two streams apart (realsense2_camera without unite): the gyro...
  std::string accel_topic;            ///< ...and the accelerometer.
  std::string ips_topic = "hedge_pos_a";  ///< marvelmind_nav/hedge_pos_a, or hedge_pos_ang for the paired-beacon heading.
  int ips_address = -1;               ///< Only fixes of this mobile beacon (-1: any).
  /// "receipt": a fix is for its receipt time less ips.delay_s (the message has no latency field);
  /// "device": timestamp_ms is the fix's time on this clock (Marvelmind's real-time timestamps).
  std::string ips_stamp = "receipt";
  double output_lag_s = 0.3;          ///< How long measurements wait for later-stamped ones, s (<= history_length).
  std::string map_frame = "map";
  std::string odom_frame = "odom";
  std::string base_link_frame = "base_link";
  bool publish_tf = true;
  /// With publish_tf: map -> odom too. False when a mapper (fusionmap_mapper_node) publishes it.
  bool publish_map_tf = true;
  bool reset_on_time_jump = true;     ///< Restart both estimates when the clock goes back.
  int queue_size = 200;               ///< Subscriber queue per topic.
};

/// Reads and checks the parameters; every problem at once (ConfigErrors), each naming its key.
/// Relative topics resolve in the node's namespace (`node`: its full name), as roscpp does.
PlanarNodeParams read_planar_node_params(const YAML::Node& params, const std::string& where, const std::string& node);

}  // namespace fusionmap::fusion
