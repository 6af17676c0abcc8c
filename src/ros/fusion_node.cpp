#include "ros/fusion_node.hpp"

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2/exceptions.h>
#include <nav_msgs/Odometry.h>

#include <algorithm>
#include <array>
#include <exception>
#include <string>

#include "core/error.hpp"

namespace fusionmap::rosnode {

namespace {

/// robot_localization's variable order.
enum { kX = 0, kY, kZ, kRoll, kPitch, kYaw, kVx, kVy, kVz, kVroll, kVpitch, kVyaw };

/// The 6 x 6 block of the 15 x 15 row-major P starting at `first`, row-major as ROS covariances are.
boost::array<double, 36> block(const std::array<double, 225>& P, int first) {
  boost::array<double, 36> out{};
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 6; ++c) out[6 * r + c] = P[15 * (first + r) + first + c];
  return out;
}

}  // namespace

FusionNode::FusionNode(::ros::NodeHandle& nh, const YAML::Node& params, const std::string& where,
                       const std::string& node)
    : fusion_(params, where, node), tf_listener_(tf_buffer_) {
  // Pose sources in a frame /tf_static does not place: robot_localization's lookup on /tf.
  fusion_.set_transform_lookup([this](const std::string& target, const std::string& source, double t,
                                      std::array<double, 7>& T) {
    try {
      if (!tf_buffer_.canTransform(target, source, ::ros::Time(t))) return false;
      const auto& tr = tf_buffer_.lookupTransform(target, source, ::ros::Time(t)).transform;
      T = {tr.translation.x, tr.translation.y, tr.translation.z, tr.rotation.x, tr.rotation.y, tr.rotation.z,
           tr.rotation.w};
      return true;
    } catch (const tf2::TransformException&) {
      return false;
    }
  });
  const auto& sources = fusion_.sources();
  for (std::size_t i = 0; i < sources.size(); ++i) {
    ::ros::TransportHints hints;
    if (sources[i].nodelay) hints = hints.tcpNoDelay();
    const int source = static_cast<int>(i);
    subscribers_.push_back(nh.subscribe<topic_tools::ShapeShifter>(
        sources[i].topic, sources[i].queue_size,
        boost::function<void(const Event&)>([this, source](const Event& ev) { on_message(source, ev); }),
        ::ros::VoidConstPtr(), hints));
    ROS_INFO("fusionmap_node: subscribed to %s (%s), queue %d", sources[i].topic.c_str(), sources[i].types.c_str(),
             sources[i].queue_size);
  }
  tf_static_ = nh.subscribe<topic_tools::ShapeShifter>(
      "/tf_static", 100, boost::function<void(const Event&)>([this](const Event& ev) { on_tf_static(ev); }));
  odometry_ = nh.advertise<nav_msgs::Odometry>("odometry/filtered", 20);
  if (fusion_.has_map()) {
    odometry_map_ = nh.advertise<nav_msgs::Odometry>("odometry/filtered_map", 20);
    ROS_INFO("fusionmap_node: absolute sources configured: %s -> %s from every source, %s -> %s without the "
             "absolute ones (REP-105)", fusion_.map_frame().c_str(), fusion_.odom_frame().c_str(),
             fusion_.odom_frame().c_str(), fusion_.base_link_frame().c_str());
  }
  // robot_localization's set_pose topic and service.
  set_pose_ = nh.subscribe("set_pose", 10, &FusionNode::on_set_pose, this);
  set_pose_service_ = nh.advertiseService("set_pose", &FusionNode::on_set_pose_service, this);
  diagnostics_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  diagnostics_timer_ = nh.createTimer(::ros::Duration(1.0), &FusionNode::publish_diagnostics, this);
  timer_ = nh.createTimer(::ros::Duration(1.0 / fusion_.frequency()), &FusionNode::publish, this);
  for (const std::string& line : fusion_.defaults()) ROS_INFO("fusionmap_node: %s", line.c_str());
  for (const std::string& line : fusion_.warnings()) {
    ROS_WARN("fusionmap_node: parameter %s (docs/ros_node.md, migration)", line.c_str());
  }
}

const std::vector<uint8_t>& FusionNode::bytes(const topic_tools::ShapeShifter& m) {
  buffer_.resize(m.size());
  ::ros::serialization::OStream out(buffer_.data(), static_cast<uint32_t>(buffer_.size()));
  m.write(out);
  return buffer_;
}

void FusionNode::on_message(int source, const Event& ev) {
  const topic_tools::ShapeShifter& m = *ev.getConstMessage();
  try {
    fusion_.push(source, bytes(m), m.getDataType(), m.getMessageDefinition(), ev.getReceiptTime().toSec());
  } catch (const Error& e) {
    ++unreadable_;
    ROS_WARN_THROTTLE(5.0, "fusionmap_node: message skipped (%ld so far): %s", unreadable_, e.what());
  } catch (const std::exception& e) {
    // Not an input error: a bug or resource failure. Counted and logged; the node carries on.
    ++unreadable_;
    ROS_ERROR_THROTTLE(5.0, "fusionmap_node: message skipped on an unexpected error (%ld so far): %s", unreadable_,
                       e.what());
  }
}

void FusionNode::on_tf_static(const Event& ev) {
  const topic_tools::ShapeShifter& m = *ev.getConstMessage();
  try {
    if (m.getDataType() != "tf2_msgs/TFMessage") throw Error("/tf_static carries " + m.getDataType());
    fusion_.add_static_transforms(bytes(m));
  } catch (const Error& e) {
    ++unreadable_;
    ROS_WARN_THROTTLE(5.0, "fusionmap_node: /tf_static message skipped: %s", e.what());
  }
}

namespace {

nav_msgs::Odometry odometry_message(const fusion::LiveFusion::Estimate& e, const std::string& frame,
                                    const std::string& child) {
  const auto& x = e.x;
  nav_msgs::Odometry o;
  o.header.stamp = ::ros::Time(e.t);
  o.header.frame_id = frame;
  o.child_frame_id = child;
  o.pose.pose.position.x = x[kX];
  o.pose.pose.position.y = x[kY];
  o.pose.pose.position.z = x[kZ];
  o.pose.pose.orientation.x = e.q_xyzw[0];
  o.pose.pose.orientation.y = e.q_xyzw[1];
  o.pose.pose.orientation.z = e.q_xyzw[2];
  o.pose.pose.orientation.w = e.q_xyzw[3];
  o.pose.covariance = block(e.P, kX);  // x y z roll pitch yaw, as robot_localization publishes it.
  // The twist in base_link, as the state holds it.
  o.twist.twist.linear.x = x[kVx];
  o.twist.twist.linear.y = x[kVy];
  o.twist.twist.linear.z = x[kVz];
  o.twist.twist.angular.x = x[kVroll];
  o.twist.twist.angular.y = x[kVpitch];
  o.twist.twist.angular.z = x[kVyaw];
  o.twist.covariance = block(e.P, kVx);
  return o;
}

geometry_msgs::TransformStamped transform(double t, const std::string& frame, const std::string& child,
                                          const std::array<double, 7>& T) {
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ::ros::Time(t);
  tf.header.frame_id = frame;
  tf.child_frame_id = child;
  tf.transform.translation.x = T[0];
  tf.transform.translation.y = T[1];
  tf.transform.translation.z = T[2];
  tf.transform.rotation.x = T[3];
  tf.transform.rotation.y = T[4];
  tf.transform.rotation.z = T[5];
  tf.transform.rotation.w = T[6];
  return tf;
}

}  // namespace

void FusionNode::publish(const ::ros::TimerEvent&) {
  const double now = ::ros::Time::now().toSec();
  // After the clock went back, estimates waiting for their odom -> base_link are of the old
  // timeline: they would never be covered, and would hold up every later one.
  if (fusion_.check_clock(now)) pending_map_.clear();
  // Every output due: one for robot_localization's engine; the planar engine's final grid outputs
  // (several after its start, which waits for the IPS's start window).
  fusion::LiveFusion::Output out;
  for (int k = 0; k < 1000 && fusion_.output(now, out); ++k) publish(out);
  for (const std::string& line : fusion_.take_notices()) ROS_WARN("fusionmap_node: %s", line.c_str());
}

void FusionNode::publish(const fusion::LiveFusion::Output& out) {
  const auto& e = out.odom_base;
  const std::array<double, 7> T_world_base{e.x[kX], e.x[kY], e.x[kZ], e.q_xyzw[0], e.q_xyzw[1], e.q_xyzw[2], e.q_xyzw[3]};
  odometry_.publish(odometry_message(e, fusion_.world_frame(), fusion_.base_link_frame()));
  if (fusion_.publish_tf()) {
    if (fusion_.world_frame() == fusion_.odom_frame()) {
      broadcaster_.sendTransform(transform(e.t, fusion_.odom_frame(), fusion_.base_link_frame(), T_world_base));
    } else {
      pending_map_.push_back({e.t, T_world_base});
      publish_map_to_odom();
    }
  }
  ++published_;
  if (!out.has_map) return;
  odometry_map_.publish(odometry_message(out.map_base, fusion_.map_frame(), fusion_.base_link_frame()));
  if (fusion_.publish_map_tf()) {
    broadcaster_.sendTransform(transform(out.map_base.t, fusion_.map_frame(), fusion_.odom_frame(), out.T_map_odom));
  }
}

void FusionNode::publish_map_to_odom() {
  // robot_localization's map-frame node: map -> odom = T_map_base T_odom_base^-1, with odom ->
  // base_link from the node that publishes it, at the estimate's time. That transform comes a
  // tick later than the estimate (the other node publishes at its own rate): the estimates wait,
  // up to a second, until /tf has odom -> base_link at their time.
  const std::string &map = fusion_.map_frame(), &odom = fusion_.odom_frame(), &base = fusion_.base_link_frame();
  while (!pending_map_.empty()) {
    const auto& [t, T_map_base] = pending_map_.front();
    if (!tf_buffer_.canTransform(odom, base, ::ros::Time(t))) {
      if (pending_map_.back().first - t <= 1.0) return;
      ++map_to_odom_missed_;
      ROS_WARN_THROTTLE(5.0, "fusionmap_node: no %s -> %s at t = %.3f s within 1 s: no %s -> %s for it (%ld so far)",
                        odom.c_str(), base.c_str(), t, map.c_str(), odom.c_str(), map_to_odom_missed_);
      pending_map_.pop_front();
      continue;
    }
    const geometry_msgs::TransformStamped odom_base = tf_buffer_.lookupTransform(odom, base, ::ros::Time(t));
    tf2::Transform map_base, odom_to_base;
    map_base.setOrigin(tf2::Vector3(T_map_base[0], T_map_base[1], T_map_base[2]));
    map_base.setRotation(tf2::Quaternion(T_map_base[3], T_map_base[4], T_map_base[5], T_map_base[6]));
    const auto& tr = odom_base.transform;
    odom_to_base.setOrigin(tf2::Vector3(tr.translation.x, tr.translation.y, tr.translation.z));
    odom_to_base.setRotation(tf2::Quaternion(tr.rotation.x, tr.rotation.y, tr.rotation.z, tr.rotation.w));
    const tf2::Transform map_odom = map_base * odom_to_base.inverse();
    const tf2::Vector3 p = map_odom.getOrigin();
    const tf2::Quaternion q = map_odom.getRotation();
    broadcaster_.sendTransform(transform(t, map, odom, {p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}));
    pending_map_.pop_front();
  }
}

void FusionNode::publish_diagnostics(const ::ros::TimerEvent&) {
  const ::ros::Time now = ::ros::Time::now();
  diagnostic_msgs::DiagnosticArray a;
  a.header.stamp = now;
  for (const fusion::LiveFusion::Status& s : fusion_.status(now.toSec())) {
    diagnostic_msgs::DiagnosticStatus d;
    d.level = static_cast<int8_t>(s.level);
    d.name = s.name;
    d.message = s.message;
    d.hardware_id = ::ros::this_node::getName();
    for (const auto& [key, value] : s.values) {
      diagnostic_msgs::KeyValue kv;
      kv.key = key;
      kv.value = value;
      d.values.push_back(kv);
    }
    a.status.push_back(d);
  }
  diagnostics_.publish(a);
}

namespace {

/// What set_pose takes from a message: the time (robot_localization takes an unstamped pose, as
/// rostopic pub sends it, as of now), the pose and its x y z roll pitch yaw variances.
struct SetPoseArgs {
  double t;
  std::array<double, 7> pose;
  std::array<double, 6> variances;
};

SetPoseArgs set_pose_args(const geometry_msgs::PoseWithCovarianceStamped& m) {
  const auto& p = m.pose.pose;
  SetPoseArgs a;
  for (int i = 0; i < 6; ++i) a.variances[i] = std::max(m.pose.covariance[7 * i], 1e-9);
  a.t = m.header.stamp.isZero() ? ::ros::Time::now().toSec() : m.header.stamp.toSec();
  a.pose = {p.position.x, p.position.y, p.position.z, p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w};
  return a;
}

}  // namespace

void FusionNode::on_set_pose(const geometry_msgs::PoseWithCovarianceStamped::ConstPtr& m) {
  try {
    const SetPoseArgs a = set_pose_args(*m);
    fusion_.set_pose(m->header.frame_id, a.t, a.pose, a.variances);
  } catch (const std::exception& e) {
    ROS_WARN("fusionmap_node: set_pose refused: %s", e.what());
  }
  for (const std::string& line : fusion_.take_notices()) ROS_WARN("fusionmap_node: %s", line.c_str());
}

bool FusionNode::on_set_pose_service(robot_localization::SetPose::Request& req, robot_localization::SetPose::Response&) {
  bool ok = true;
  try {
    const SetPoseArgs a = set_pose_args(req.pose);
    fusion_.set_pose(req.pose.header.frame_id, a.t, a.pose, a.variances);
  } catch (const std::exception& e) {
    ROS_WARN("fusionmap_node: set_pose (service) refused: %s", e.what());
    ok = false;
  }
  for (const std::string& line : fusion_.take_notices()) ROS_WARN("fusionmap_node: %s", line.c_str());
  return ok;
}

void FusionNode::report() const {
  ROS_INFO("fusionmap_node: %ld estimates published, %ld messages skipped as unreadable", published_, unreadable_);
  for (const std::string& line : fusion_.report()) ROS_INFO("fusionmap_node: %s", line.c_str());
}

}  // namespace fusionmap::rosnode
