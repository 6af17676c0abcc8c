#pragma once
// Bags for the bag-fusion tests: test2.bag with its wheel odometry biased, and messages added in
// time order.
#include <algorithm>
#include <vector>

#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "io/ros_msgs.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion::bag_test {

inline const std::string kOdom = "/jackal_velocity_controller/odom";

inline BagFusionConfig rl_config() { return load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml")); }

inline uint32_t add_connection(Bag& bag, const std::string& topic, const std::string& type, const std::string& definition = "") {
  const uint32_t id = static_cast<uint32_t>(bag.connections.rbegin()->first + 1);
  bag.connections[id] = BagConnection{id, topic, type, "*", definition};
  return id;
}

/// Inserts messages keeping the bag in time order.
inline void insert_sorted(Bag& bag, std::vector<BagMessage> extra) {
  bag.messages.insert(bag.messages.end(), extra.begin(), extra.end());
  std::stable_sort(bag.messages.begin(), bag.messages.end(),
                   [](const BagMessage& a, const BagMessage& b) { return a.t_record < b.t_record; });
}

/// test2.bag with its wheel odometry made to over-read speed by 8 %: the drift the absolute
/// sources must take out.
inline Bag biased_bag() {
  Bag bag = read_bag(test::kTest2Bag);
  uint32_t odom = 0;
  for (const auto& [id, c] : bag.connections)
    if (c.topic == kOdom) odom = id;
  for (BagMessage& m : bag.messages) {
    if (m.connection != odom) continue;
    ros::Odometry o = ros::decode_odometry(m.data);
    o.linear *= 1.08;
    m.data = ros::encode(o);
  }
  return bag;
}

inline Eigen::Isometry3d pose_at(const Trajectory& tr, std::size_t k) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = tr[k].q.toRotationMatrix();
  T.translation() = tr[k].p;
  return T;
}

}  // namespace fusionmap::fusion::bag_test
