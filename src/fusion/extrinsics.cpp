#include "fusion/extrinsics.hpp"

#include <fmt/format.h>

#include <cmath>
#include <deque>
#include <set>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap::fusion {

namespace {

Eigen::Isometry3d to_isometry(const Eigen::Vector3d& t, const Eigen::Quaterniond& q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

bool same(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff() < 1e-9; }

}  // namespace

std::optional<Eigen::Isometry3d> read_T_base_sensor(YamlReader& r, const std::string& key) {
  if (!r.has(key)) return std::nullopt;
  YamlReader t = r.child(key);
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
  t.read("xyz", xyz);
  t.read("rpy", rpy);
  t.finish();
  if (!xyz.allFinite()) throw t.error("xyz", "must be finite (m)");
  if (!rpy.allFinite()) throw t.error("rpy", "must be finite (rad)");
  return to_isometry(xyz, quat_from_rpy(rpy.x(), rpy.y(), rpy.z()));
}

void StaticTransforms::add_static(const ros::TfMessage& m) {
  for (const ros::TransformStamped& t : m.transforms) {
    edges_.push_back({t.header.frame_id, t.child_frame_id, to_isometry(t.translation, t.rotation)});
  }
}

StaticTransforms::StaticTransforms(const Bag& bag) {
  for (const BagMessage* m : bag.on_topic("/tf_static")) add_static(ros::decode_tf_message(m->data));
  // /tf: a parent-child pair whose transform never changes is a static frame broadcast there.
  std::map<std::pair<std::string, std::string>, std::pair<Eigen::Isometry3d, bool>> dynamic;
  for (const BagMessage* m : bag.on_topic("/tf")) {
    for (const ros::TransformStamped& t : ros::decode_tf_message(m->data).transforms) {
      const auto key = std::make_pair(t.header.frame_id, t.child_frame_id);
      const Eigen::Isometry3d T = to_isometry(t.translation, t.rotation);
      auto it = dynamic.find(key);
      if (it == dynamic.end()) {
        dynamic.emplace(key, std::make_pair(T, true));
      } else if (!same(it->second.first, T)) {
        it->second.second = false;
      }
    }
  }
  for (const auto& [key, value] : dynamic) {
    if (value.second) edges_.push_back({key.first, key.second, value.first});
  }
}

std::optional<Eigen::Isometry3d> StaticTransforms::lookup(const std::string& base, const std::string& frame) const {
  // Breadth-first from base over the edges, either way; T maps frame coordinates into base.
  std::map<std::string, Eigen::Isometry3d> T_base;
  T_base[base] = Eigen::Isometry3d::Identity();
  std::deque<std::string> todo{base};
  while (!todo.empty()) {
    const std::string f = todo.front();
    todo.pop_front();
    if (f == frame) return T_base.at(f);
    for (const Edge& e : edges_) {
      if (e.parent == f && !T_base.count(e.child)) {
        T_base[e.child] = T_base.at(f) * e.T_parent_child;
        todo.push_back(e.child);
      } else if (e.child == f && !T_base.count(e.parent)) {
        T_base[e.parent] = T_base.at(f) * e.T_parent_child.inverse();
        todo.push_back(e.parent);
      }
    }
  }
  return std::nullopt;
}

Extrinsic resolve_extrinsic(const std::string& sensor, const std::string& frame, const std::string& base_frame,
                            const std::optional<Eigen::Isometry3d>& from_config, const StaticTransforms& tf,
                            const std::optional<Eigen::Isometry3d>& from_calibration) {
  Extrinsic e;
  e.sensor = sensor;
  e.frame = frame;
  if (from_config) {
    e.source = "config";
    e.T_base_sensor = *from_config;
  } else if (frame.empty() || frame == base_frame) {
    e.source = "base_link itself";
  } else if (const auto T = tf.lookup(base_frame, frame)) {
    e.source = "/tf_static";
    e.T_base_sensor = *T;
  } else if (from_calibration) {
    e.source = "calibration.yaml";
    e.T_base_sensor = *from_calibration;
  } else {
    e.source = "identity (not found)";
  }
  return e;
}

ros::Imu imu_in_base(const ros::Imu& m, const Eigen::Isometry3d& T_base_imu) {
  const Eigen::Matrix3d R = T_base_imu.linear();
  const Eigen::Vector3d r = T_base_imu.translation();
  ros::Imu b = m;
  b.header.frame_id = "base_link";
  const Eigen::Quaterniond q_base_imu(R);
  b.orientation = (m.orientation.normalized() * q_base_imu.conjugate()).normalized();
  b.orientation_covariance = R * m.orientation_covariance * R.transpose();
  b.angular_velocity = R * m.angular_velocity;
  b.angular_velocity_covariance = R * m.angular_velocity_covariance * R.transpose();
  const Eigen::Vector3d& w = b.angular_velocity;
  b.linear_acceleration = R * m.linear_acceleration - w.cross(w.cross(r));
  b.linear_acceleration_covariance = R * m.linear_acceleration_covariance * R.transpose();
  // Covariances flagged absent (-1 first entry) stay flagged.
  if (ros::covariance_absent(m.orientation_covariance)) b.orientation_covariance = m.orientation_covariance;
  if (ros::covariance_absent(m.angular_velocity_covariance)) b.angular_velocity_covariance = m.angular_velocity_covariance;
  if (ros::covariance_absent(m.linear_acceleration_covariance)) b.linear_acceleration_covariance = m.linear_acceleration_covariance;
  return b;
}

ros::Imu imu_in_sensor(const ros::Imu& m, const Eigen::Isometry3d& T_base_imu) {
  const Eigen::Matrix3d R = T_base_imu.linear();
  const Eigen::Vector3d r = T_base_imu.translation();
  ros::Imu s = m;
  const Eigen::Quaterniond q_base_imu(R);
  s.orientation = (m.orientation.normalized() * q_base_imu).normalized();
  s.orientation_covariance = R.transpose() * m.orientation_covariance * R;
  s.angular_velocity = R.transpose() * m.angular_velocity;
  s.angular_velocity_covariance = R.transpose() * m.angular_velocity_covariance * R;
  const Eigen::Vector3d& w = m.angular_velocity;
  s.linear_acceleration = R.transpose() * (m.linear_acceleration + w.cross(w.cross(r)));
  s.linear_acceleration_covariance = R.transpose() * m.linear_acceleration_covariance * R;
  return s;
}

ros::Odometry odometry_in_base(const ros::Odometry& m, const Eigen::Isometry3d& T_base_child) {
  const Eigen::Matrix3d R = T_base_child.linear();
  const Eigen::Vector3d t = T_base_child.translation();
  ros::Odometry b = m;
  b.child_frame_id = "base_link";
  const Eigen::Isometry3d T_odom_base = to_isometry(m.position, m.orientation) * T_base_child.inverse();
  b.position = T_odom_base.translation();
  b.orientation = Eigen::Quaterniond(T_odom_base.linear()).normalized();
  b.angular = R * m.angular;
  b.linear = R * m.linear - b.angular.cross(t);
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = R;
  J.bottomRightCorner<3, 3>() = R;
  b.twist_covariance = J * m.twist_covariance * J.transpose();
  return b;
}

}  // namespace fusionmap::fusion
