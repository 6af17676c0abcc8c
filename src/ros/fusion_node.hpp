#pragma once
// fusionmap_node: bag fusion on live ROS 1 topics (fusion/live_fusion.hpp).
//   - Subscribes to every configured source with any message type, and reads each message with
//     fusionmap's own decoders, the same code as `fusionmap fuse-bag`; /tf_static gives mountings.
//   - Publishes nav_msgs/Odometry with covariance on odometry/filtered and odom -> base_link on
//     /tf (REP-105), at `frequency`, whenever the filter's time has moved on. With absolute
//     sources (ips, range), odom -> base_link comes from every other source, and the global
//     estimate is published on odometry/filtered_map with map -> odom on /tf.
// A message that cannot be read (wrong type, malformed) is counted and logged, never fatal.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <topic_tools/shape_shifter.h>

#include <array>
#include <deque>
#include <utility>
#include <vector>

#include "fusion/live_fusion.hpp"
#include "ros/set_pose_srv.h"

namespace fusionmap::rosnode {

class FusionNode {
 public:
  /// Throws fusionmap::Error (a ConfigError naming the key) for bad parameters.
  /// `node` is the node's full name (relative topics resolve in its namespace, as roscpp does).
  FusionNode(::ros::NodeHandle& nh, const YAML::Node& params, const std::string& where, const std::string& node);
  /// Logs the message counts, the mountings and each source's statistics.
  void report() const;

 private:
  using Event = ::ros::MessageEvent<topic_tools::ShapeShifter const>;
  void on_message(int source, const Event& ev);
  void on_tf_static(const Event& ev);
  void publish(const ::ros::TimerEvent&);
  void publish(const fusion::LiveFusion::Output& out);
  /// Each source's rate and outcomes, and the estimates' state, on /diagnostics at 1 Hz.
  void publish_diagnostics(const ::ros::TimerEvent&);
  void on_set_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m);
  /// robot_localization's set_pose service (ros/set_pose_srv.h): the same as the topic. Refused
  /// (false) when the pose cannot be applied.
  bool on_set_pose_service(robot_localization::SetPose::Request& req, robot_localization::SetPose::Response&);
  /// world_frame map: map -> odom for the estimates whose time /tf's odom -> base_link covers.
  void publish_map_to_odom();
  /// The message's bytes, as a bag stores them.
  const std::vector<uint8_t>& bytes(const topic_tools::ShapeShifter& m);

  fusion::LiveFusion fusion_;
  std::vector<::ros::Subscriber> subscribers_;
  ::ros::Subscriber tf_static_;
  ::ros::Subscriber set_pose_;
  ::ros::ServiceServer set_pose_service_;
  ::ros::Publisher odometry_;
  ::ros::Publisher odometry_map_;  ///< With absolute sources: the global estimate, in map_frame.
  tf2_ros::TransformBroadcaster broadcaster_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  std::deque<std::pair<double, std::array<double, 7>>> pending_map_;  ///< world_frame map: (t, T_map_base).
  long map_to_odom_missed_ = 0;
  ::ros::Timer timer_;
  ::ros::Publisher diagnostics_;
  ::ros::Timer diagnostics_timer_;
  std::vector<uint8_t> buffer_;
  long published_ = 0;
  long unreadable_ = 0;  ///< Messages refused: wrong type, malformed, or an anchor not found.
};

}  // namespace fusionmap::rosnode
