#include "ros/mapper_node.hpp"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/exceptions.h>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/ros_image.hpp"
#include "io/ros_msgs.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/ply.hpp"

namespace fusionmap::rosnode {

namespace {

Eigen::Isometry3d isometry(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = p;
  return T;
}

geometry_msgs::TransformStamped transform_message(const Eigen::Isometry3d& T, const ::ros::Time& stamp,
                                                  const std::string& parent, const std::string& child) {
  geometry_msgs::TransformStamped m;
  m.header.stamp = stamp;
  m.header.frame_id = parent;
  m.child_frame_id = child;
  const Eigen::Quaterniond q(T.linear());
  m.transform.translation.x = T.translation().x();
  m.transform.translation.y = T.translation().y();
  m.transform.translation.z = T.translation().z();
  m.transform.rotation.x = q.x();
  m.transform.rotation.y = q.y();
  m.transform.rotation.z = q.z();
  m.transform.rotation.w = q.w();
  return m;
}

/// The grid as nav_msgs/OccupancyGrid: -1 unknown, else the occupancy probability in percent
/// (row-major from the bottom row, as GlobalGrid keeps it).
nav_msgs::OccupancyGrid grid_message(const mapping::GlobalGrid& g, const ::ros::Time& stamp, const std::string& frame) {
  nav_msgs::OccupancyGrid m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  m.info.map_load_time = stamp;
  m.info.resolution = static_cast<float>(g.cell_size_m);
  m.info.width = static_cast<uint32_t>(g.width);
  m.info.height = static_cast<uint32_t>(g.height);
  m.info.origin.position.x = g.origin_m.x();
  m.info.origin.position.y = g.origin_m.y();
  m.info.origin.orientation.w = 1.0;
  m.data.resize(g.log_odds.size());
  for (std::size_t k = 0; k < g.log_odds.size(); ++k) {
    const float l = g.log_odds[k];
    m.data[k] = l == 0.0f ? -1 : static_cast<int8_t>(std::lround(100.0 / (1.0 + std::exp(-l))));
  }
  return m;
}

sensor_msgs::PointCloud2 cloud_message(const mapping::Cloud& c, const ::ros::Time& stamp, const std::string& frame) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = stamp;
  m.header.frame_id = frame;
  sensor_msgs::PointCloud2Modifier mod(m);
  mod.setPointCloud2FieldsByString(2, "xyz", "rgb");
  mod.resize(c.size());
  sensor_msgs::PointCloud2Iterator<float> x(m, "x"), y(m, "y"), z(m, "z");
  sensor_msgs::PointCloud2Iterator<uint8_t> r(m, "r"), g(m, "g"), b(m, "b");
  for (const mapping::ColouredPoint& p : c) {
    *x = p.p.x(), *y = p.p.y(), *z = p.p.z(), *r = p.r, *g = p.g, *b = p.b;
    ++x, ++y, ++z, ++r, ++g, ++b;
  }
  return m;
}

}  // namespace

MapperNode::MapperNode(::ros::NodeHandle& nh, ::ros::NodeHandle& private_nh, const mapping::MapperNodeParams& p)
    : p_(p), calib_(read_calibration(p.calibration)), tf_listener_(tf_buffer_) {
  if (!p_.database.empty()) {
    db_ = std::make_unique<mapping::MapDatabase>(p_.database, p_.mapper.database.synchronous == "normal"
                                                                  ? mapping::Synchronous::kNormal
                                                                  : mapping::Synchronous::kFull);
  }
  const auto sub = [&](const std::string& topic, const boost::function<void(const Event&)>& f) {
    subs_.push_back(nh.subscribe<topic_tools::ShapeShifter>(topic, p_.queue_size, f));
    ROS_INFO("fusionmap_mapper_node: subscribed to %s", subs_.back().getTopic().c_str());
  };
  sub(p_.rgb_topic, [this](const Event& ev) { on_image(true, ev); });
  sub(p_.depth_topic, [this](const Event& ev) { on_image(false, ev); });
  sub(p_.camera_info_topic, [this](const Event& ev) { on_camera_info(ev); });
  subs_.push_back(nh.subscribe<topic_tools::ShapeShifter>(
      p_.odom_topic, 200, boost::function<void(const Event&)>([this](const Event& ev) { on_odometry(ev); })));
  ROS_INFO("fusionmap_mapper_node: odometry from %s", subs_.back().getTopic().c_str());
  grid_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  cloud_pub_ = nh.advertise<sensor_msgs::PointCloud2>("mapper/cloud", 1, true);
  path_pub_ = nh.advertise<nav_msgs::Path>("mapper/path", 1, true);
  save_ = private_nh.advertiseService("save", &MapperNode::on_save, this);
  pause_ = private_nh.advertiseService("pause", &MapperNode::on_pause, this);
  map_timer_ = nh.createTimer(::ros::Duration(1.0 / p_.map_update_rate), &MapperNode::publish_map, this);
  tf_timer_ = nh.createTimer(::ros::Duration(1.0 / p_.tf_rate), &MapperNode::publish_tf, this);
}

const std::vector<uint8_t>& MapperNode::bytes(const topic_tools::ShapeShifter& m) {
  buffer_.resize(m.size());
  ::ros::serialization::OStream out(buffer_.data(), static_cast<uint32_t>(buffer_.size()));
  m.write(out);
  return buffer_;
}

void MapperNode::on_camera_info(const Event& ev) {
  if (mapper_) return;  // A camera's intrinsics do not change.
  try {
    const ros::CameraInfo info = ros::decode_camera_info(bytes(*ev.getConstMessage()));
    if (!(info.K[0] > 0 && info.K[4] > 0)) throw Error("the camera matrix K has no focal length");
    CameraIntrinsics K = calib_.camera;
    K.width = static_cast<int>(info.width);
    K.height = static_cast<int>(info.height);
    K.fx = info.K[0], K.fy = info.K[4], K.cx = info.K[2], K.cy = info.K[5];
    K.depth_scale = 1000.0;  // Depth is taken in millimetres, as the map stores it.
    mapper_ = std::make_unique<mapping::LiveMapper>(K, calib_, p_.mapper, db_.get(), p_.live);
    const std::string what = !db_ ? "" : (p_.localization ? ", localizing in " : ", writing ") + p_.database;
    ROS_INFO("fusionmap_mapper_node: camera %dx%d, fx %.2f fy %.2f cx %.2f cy %.2f%s", K.width, K.height, K.fx, K.fy,
             K.cx, K.cy, what.c_str());
  } catch (const Error& e) {
    ++unreadable_;
    ROS_WARN_THROTTLE(5.0, "fusionmap_mapper_node: %s: %s", p_.camera_info_topic.c_str(), e.what());
  }
}

void MapperNode::on_image(bool colour, const Event& ev) {
  if (paused_) {
    paused_frames_ += colour;
    return;
  }
  try {
    const ros::Image m = ros::decode_image(bytes(*ev.getConstMessage()));
    std::string why;
    long out_of_range = 0;
    std::optional<cv::Mat> img = colour ? image_to_bgr(m, why) : image_to_depth_mm(m, why, out_of_range);
    if (!img) throw Error(why);
    if (!colour) img->convertTo(*img, CV_32F, 1e-3);
    auto& q = colour ? colour_ : depth_;
    q.emplace_back(m.header.stamp, std::move(*img));
    if (q.size() > 10) {
      q.pop_front();
      ++unpaired_;
    }
    pair_frames();
  } catch (const Error& e) {
    ++unreadable_;
    ROS_WARN_THROTTLE(5.0, "fusionmap_mapper_node: %s: %s", colour ? p_.rgb_topic.c_str() : p_.depth_topic.c_str(),
                      e.what());
  }
}

void MapperNode::pair_frames() {
  while (!colour_.empty() && !depth_.empty()) {
    const double tc = colour_.front().first, td = depth_.front().first;
    if (std::abs(tc - td) <= p_.sync_tolerance) {
      RgbdFrame f;
      f.t = tc;
      f.rgb = std::move(colour_.front().second);
      f.depth = std::move(depth_.front().second);
      colour_.pop_front();
      depth_.pop_front();
      ++frames_;
      if (mapper_) {
        mapper_->add_frame(std::move(f));
        update();
      }
      continue;
    }
    (tc < td ? colour_ : depth_).pop_front();  // The older one has no partner.
    ++unpaired_;
  }
}

void MapperNode::on_odometry(const Event& ev) {
  try {
    const ros::Odometry o = ros::decode_odometry(bytes(*ev.getConstMessage()));
    ++odometry_;
    if (!mapper_) return;  // Before the camera's intrinsics: no frame can use it yet.
    Eigen::Matrix3d cov;
    const int idx[3] = {0, 1, 5};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) cov(r, c) = o.pose_covariance(idx[r], idx[c]);
    const bool has_cov = cov(0, 0) > 0 && cov(1, 1) > 0 && cov(2, 2) > 0;
    mapper_->add_odometry(o.header.stamp, isometry(o.position, o.orientation), has_cov ? &cov : nullptr);
    update();
  } catch (const Error& e) {
    ++unreadable_;
    ROS_WARN_THROTTLE(5.0, "fusionmap_mapper_node: %s: %s", p_.odom_topic.c_str(), e.what());
  }
}

void MapperNode::update() {
  const mapping::LiveMapper::Update u = mapper_->update();
  if (u.optimised) {
    ++optimisations_;
    ROS_INFO("fusionmap_mapper_node: %d closure(s) at node %zu: graph optimised (%d links rejected)", u.closures,
             mapper_->run().nodes.size(), mapper_->run().graph.rejected_links);
  }
  if (u.relocalized && !localized_) {
    localized_ = true;
    ROS_INFO("fusionmap_mapper_node: localized in the map at t = %.3f s", mapper_->anchor()->t);
  }
  if (u.nodes > 0 || u.optimised || u.relocalized) compute_map_to_odom();
}

bool MapperNode::compute_map_to_odom() {
  const std::optional<mapping::LiveMapper::Anchor> a = mapper_ ? mapper_->anchor() : std::nullopt;
  if (!a) return false;
  try {
    const ::ros::Time t(a->t);
    if (!tf_buffer_.canTransform(p_.odom_frame, p_.base_link_frame, t)) return false;
    const auto& tr = tf_buffer_.lookupTransform(p_.odom_frame, p_.base_link_frame, t).transform;
    const Eigen::Isometry3d T_odom_base =
        isometry({tr.translation.x, tr.translation.y, tr.translation.z},
                 Eigen::Quaterniond(tr.rotation.w, tr.rotation.x, tr.rotation.y, tr.rotation.z));
    T_map_odom_ = a->T_map_base * T_odom_base.inverse();
    anchor_t_ = a->t;
    return true;
  } catch (const tf2::TransformException& e) {
    ROS_WARN_THROTTLE(5.0, "fusionmap_mapper_node: %s -> %s: %s", p_.odom_frame.c_str(), p_.base_link_frame.c_str(),
                      e.what());
    return false;
  }
}

void MapperNode::publish_tf(const ::ros::TimerEvent&) {
  // A node whose odom -> base_link was not on /tf yet when it was made: try again.
  const std::optional<mapping::LiveMapper::Anchor> a = mapper_ ? mapper_->anchor() : std::nullopt;
  if (a && a->t != anchor_t_ && !compute_map_to_odom()) ++tf_missed_;
  if (!p_.publish_tf || !T_map_odom_) return;
  broadcaster_.sendTransform(transform_message(*T_map_odom_, ::ros::Time::now(), p_.map_frame, p_.odom_frame));
}

void MapperNode::publish_map(const ::ros::TimerEvent&) {
  if (!mapper_ || !mapper_->started() || mapper_->run().nodes.empty()) return;
  const ::ros::Time now = ::ros::Time::now();
  grid_pub_.publish(grid_message(mapper_->grid(), now, p_.map_frame));
  nav_msgs::Path path;
  path.header.stamp = now;
  path.header.frame_id = p_.map_frame;
  const std::vector<Eigen::Isometry3d> poses = mapper_->poses();
  for (std::size_t i = 0; i < poses.size(); ++i) {
    geometry_msgs::PoseStamped ps;
    ps.header.stamp = ::ros::Time(mapper_->run().nodes[i].t);
    ps.header.frame_id = p_.map_frame;
    const Eigen::Quaterniond q(poses[i].linear());
    ps.pose.position.x = poses[i].translation().x();
    ps.pose.position.y = poses[i].translation().y();
    ps.pose.position.z = poses[i].translation().z();
    ps.pose.orientation.x = q.x(), ps.pose.orientation.y = q.y(), ps.pose.orientation.z = q.z(),
    ps.pose.orientation.w = q.w();
    path.poses.push_back(ps);
  }
  path_pub_.publish(path);
  if (cloud_pub_.getNumSubscribers() > 0) cloud_pub_.publish(cloud_message(mapper_->cloud(), now, p_.map_frame));
}

bool MapperNode::on_save(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  if (!mapper_ || !mapper_->started() || mapper_->run().nodes.empty()) {
    res.success = false;
    res.message = "no node yet: nothing to save";
    return true;
  }
  try {
    mapper_->optimise();
    namespace fs = std::filesystem;
    const fs::path dir = p_.database.empty() ? fs::current_path() : fs::absolute(p_.database).parent_path();
    mapping::write_ply((dir / "cloud.ply").string(), mapper_->cloud());
    mapping::write_grid((dir / "grid").string(), mapper_->grid());
    Trajectory traj;
    const std::vector<Eigen::Isometry3d> poses = mapper_->poses();
    for (std::size_t i = 0; i < poses.size(); ++i) traj.push_back(StampedPose::at(mapper_->run().nodes[i].t, poses[i]));
    write_tum((dir / "optimized.tum").string(), traj);
    res.success = true;
    res.message = "saved " + std::to_string(poses.size()) + " nodes: cloud.ply, grid.pgm, grid.yaml, optimized.tum in " +
                  dir.string();
  } catch (const Error& e) {
    res.success = false;
    res.message = e.what();
  }
  return true;
}

bool MapperNode::on_pause(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
  paused_ = req.data;
  res.success = true;
  res.message = paused_ ? "paused: frames are ignored" : "mapping";
  ROS_INFO("fusionmap_mapper_node: %s", res.message.c_str());
  return true;
}

void MapperNode::finish() {
  if (!mapper_) {
    ROS_WARN("fusionmap_mapper_node: no CameraInfo came: nothing was mapped");
    return;
  }
  mapper_->finish();
  if (!mapper_->started()) {
    ROS_WARN("fusionmap_mapper_node: no odometry came: nothing was mapped (%ld frames)", frames_);
    return;
  }
  const mapping::MapRun& run = mapper_->run();
  if (p_.localization) {
    ROS_INFO("fusionmap_mapper_node: localization in a map of %zu nodes: %ld of %ld frames tried registered to it; "
             "%ld frames paired, %ld unpaired, %ld unreadable messages; %ld odometry messages",
             run.nodes.size(), mapper_->relocalizations(), mapper_->localization_tries(), frames_, unpaired_, unreadable_,
             odometry_);
    return;
  }
  ROS_INFO("fusionmap_mapper_node: %zu nodes, %zu links (%d loop / proximity rejected), optimised %ld times live; "
           "%ld frames paired, %ld unpaired, %ld unreadable messages, %ld paused, %ld held too long; %ld odometry "
           "messages, %d frames without a pose; detection rate %.2f Hz; map -> odom waited for /tf %ld times",
           run.nodes.size(), run.links.size(), run.graph.rejected_links, optimisations_, frames_, unpaired_,
           unreadable_, paused_frames_, mapper_->dropped_frames(), odometry_, run.no_pose, mapper_->detection_rate_hz(),
           tf_missed_);
}

}  // namespace fusionmap::rosnode
