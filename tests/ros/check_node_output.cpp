// The second half of the ROS node's integration test (node_integration.sh): reads what
// fusionmap_node published while test2.bag played into it (recorded by `rosbag record`), and
// checks it against `fuse-bag` on the same bag with the same parameters.
//   check_node_output RECORDED.bag INPUT.bag PARAMS.yaml
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>

#include "core/angles.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/rl_params.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag.hpp"

namespace fusionmap {

namespace {

std::string g_recorded, g_input, g_params;

struct Published {
  std::vector<ros::Odometry> odometry;
  std::vector<ros::TransformStamped> tf;
};

Published read_published(const std::string& path) {
  const Bag bag = read_bag(path);
  Published p;
  for (const BagMessage* m : bag.on_topic("/odometry/filtered")) p.odometry.push_back(ros::decode_odometry(m->data));
  for (const BagMessage* m : bag.on_topic("/tf")) {
    for (const auto& t : ros::decode_tf_message(m->data).transforms) p.tf.push_back(t);
  }
  return p;
}

/// The batch trajectory's position at t, linearly between its two samples around t.
Eigen::Vector3d position_at(const Trajectory& traj, double t) {
  auto it = std::lower_bound(traj.begin(), traj.end(), t, [](const StampedPose& p, double s) { return p.t < s; });
  if (it == traj.begin()) return it->p;
  if (it == traj.end()) return traj.back().p;
  const StampedPose& b = *it;
  const StampedPose& a = *(it - 1);
  const double w = (t - a.t) / (b.t - a.t);
  return a.p + w * (b.p - a.p);
}

}  // namespace

TEST(RosNode, PublishesWhereFuseBagEndsWithItsTransform) {
  const fusion::RlParams params = fusion::read_rl_params(YAML::LoadFile(g_params), g_params);
  const fusion::BagFusionRun batch = fusion::fuse_bag(read_bag(g_input), params.fusion);
  const Published out = read_published(g_recorded);
  ASSERT_GT(out.odometry.size(), 100u) << "too few estimates published";

  // Frames (REP-105), increasing stamps, and a covariance that is a covariance.
  for (std::size_t i = 0; i < out.odometry.size(); ++i) {
    const ros::Odometry& o = out.odometry[i];
    ASSERT_EQ(o.header.frame_id, "odom");
    ASSERT_EQ(o.child_frame_id, "base_link");
    if (i > 0) {
      ASSERT_GT(o.header.stamp, out.odometry[i - 1].header.stamp);
    }
    for (int k = 0; k < 6; ++k) {
      ASSERT_TRUE(o.pose_covariance(k, k) > 0 && std::isfinite(o.pose_covariance(k, k)));
      ASSERT_TRUE(o.twist_covariance(k, k) > 0 && std::isfinite(o.twist_covariance(k, k)));
    }
  }

  // The final estimate: at fuse-bag's final time, within 1 cm of its final position.
  const ros::Odometry& last = out.odometry.back();
  const Eigen::Vector3d final_batch = batch.final_state.head<3>();
  const double gap = (last.position - final_batch).norm();
  const double yaw_gap = std::abs(wrap_angle(rpy_from_quat(last.orientation).z() - batch.final_state[5]));
  std::printf("node: %zu estimates; final t=%.3f s (%.5f, %.5f, %.5f); fuse-bag t=%.3f s (%.5f, %.5f, %.5f): "
              "%.2e m, yaw %.2e rad apart\n",
              out.odometry.size(), last.header.stamp, last.position.x(), last.position.y(), last.position.z(),
              batch.final_time, final_batch.x(), final_batch.y(), final_batch.z(), gap, yaw_gap);
  EXPECT_NEAR(last.header.stamp, batch.final_time, 1e-6);
  EXPECT_LT(gap, 0.01);
  EXPECT_LT(yaw_gap, 0.01);

  // Along the way: each estimate near fuse-bag's trajectory at its stamp (they differ only where
  // a late message had not arrived yet when the node published).
  double worst = 0.0;
  for (const ros::Odometry& o : out.odometry) {
    worst = std::max(worst, (o.position - position_at(batch.filtered, o.header.stamp)).norm());
  }
  std::printf("largest gap to fuse-bag's trajectory along the run: %.4f m\n", worst);
  EXPECT_LT(worst, 0.1);  // 0.02 m measured; more when the machine is loaded and messages come later.

  // The transform: odom -> base_link, one per estimate, equal to its pose.
  std::map<double, const ros::TransformStamped*> tf_at;
  for (const auto& t : out.tf) {
    if (t.header.frame_id == "odom" && t.child_frame_id == "base_link") tf_at[t.header.stamp] = &t;
  }
  EXPECT_EQ(tf_at.size(), out.odometry.size());
  long matched = 0;
  for (const ros::Odometry& o : out.odometry) {
    auto it = tf_at.find(o.header.stamp);
    if (it == tf_at.end()) continue;
    ++matched;
    EXPECT_LT((it->second->translation - o.position).norm(), 1e-12);
    EXPECT_LT(it->second->rotation.angularDistance(o.orientation), 1e-9);
  }
  EXPECT_EQ(matched, static_cast<long>(out.odometry.size()));
}

}  // namespace fusionmap

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (argc != 4) {
    std::fprintf(stderr, "usage: check_node_output RECORDED.bag INPUT.bag PARAMS.yaml\n");
    return 2;
  }
  fusionmap::g_recorded = argv[1];
  fusionmap::g_input = argv[2];
  fusionmap::g_params = argv[3];
  return RUN_ALL_TESTS();
}
