#pragma once
// fusionmap_mapper_node: the live mapper (mapping/live_mapper.hpp) on ROS 1 topics.
//   - Subscribes to colour, aligned depth and CameraInfo (realsense2_camera's topics by default)
//     and to the localization node's odometry; colour and depth pair by stamp. Messages are read
//     with fusionmap's own decoders, as `fusionmap map` reads a bag.
//   - Publishes map -> odom on /tf (REP-105): the graph's pose of its newest node composed with
//     odom -> base_link at that node's stamp (from /tf, the localization node's), corrected at
//     each loop closure; nav_msgs/OccupancyGrid on /map, the assembled cloud (PointCloud2) on
//     mapper/cloud and the optimised path on mapper/path at map_update_rate.
//   - Writes map.db as it goes (`database`); services ~save (optimise, write cloud.ply, grid.pgm
//     and .yaml, optimized.tum beside the database) and ~pause (SetBool: frames are ignored).
#include <ros/ros.h>
#include <std_srvs/SetBool.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>
#include <topic_tools/shape_shifter.h>

#include <deque>
#include <memory>
#include <optional>

#include "io/calibration.hpp"
#include "io/rgbd.hpp"
#include "mapping/live_mapper.hpp"
#include "mapping/map_database.hpp"
#include "mapping/mapper_node_params.hpp"

namespace fusionmap::rosnode {

class MapperNode {
 public:
  /// Throws fusionmap::Error for bad parameters or files.
  MapperNode(::ros::NodeHandle& nh, ::ros::NodeHandle& private_nh, const mapping::MapperNodeParams& p);
  /// Optimises, and logs what was mapped (the node's last words).
  void finish();

 private:
  using Event = ::ros::MessageEvent<topic_tools::ShapeShifter const>;
  void on_image(bool colour, const Event& ev);
  void on_camera_info(const Event& ev);
  void on_odometry(const Event& ev);
  void pair_frames();
  void update();
  void publish_map(const ::ros::TimerEvent&);
  void publish_tf(const ::ros::TimerEvent&);
  /// map -> odom from the newest node; false while odom -> base_link at its stamp is not known.
  bool compute_map_to_odom();
  bool on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res);
  bool on_pause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res);
  const std::vector<uint8_t>& bytes(const topic_tools::ShapeShifter& m);

  mapping::MapperNodeParams p_;
  Calibration calib_;
  std::unique_ptr<mapping::MapDatabase> db_;
  std::unique_ptr<mapping::LiveMapper> mapper_;  ///< Made at the first CameraInfo.
  std::deque<std::pair<double, cv::Mat>> colour_, depth_;
  std::vector<::ros::Subscriber> subs_;
  ::ros::Publisher grid_pub_, cloud_pub_, path_pub_;
  ::ros::ServiceServer save_, pause_;
  ::ros::Timer map_timer_, tf_timer_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster broadcaster_;
  std::optional<Eigen::Isometry3d> T_map_odom_;
  double anchor_t_ = -1.0;  ///< The node map -> odom was computed at.
  std::vector<uint8_t> buffer_;
  bool paused_ = false;
  bool localized_ = false;  ///< Localization: the first registration has been logged.
  long frames_ = 0, paused_frames_ = 0, unreadable_ = 0, unpaired_ = 0, odometry_ = 0, optimisations_ = 0;
  long tf_missed_ = 0;
};

}  // namespace fusionmap::rosnode
