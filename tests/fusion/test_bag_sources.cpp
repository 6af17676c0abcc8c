// The message types a ROS robot records, fused from bags: test2.bag's wheel odometry sent as a
// TwistWithCovarianceStamped instead must give the same run; Marvelmind hedge_pos_ang fixes and
// sensor_msgs/Range distances to anchors in /tf_static, synthesised from the original run's
// trajectory, must pull a run whose wheel odometry is biased back onto that trajectory.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/bag_stream.hpp"
#include "fusion/config.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag_writer.hpp"
#include "fusion/bag_test_util.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

using test::kTest2Bag;
using namespace bag_test;

double final_gap(const Trajectory& truth, const BagFusionRun& run) {
  return (run.filtered.back().p - truth[std::min(truth.size(), run.filtered.size()) - 1].p).head<2>().norm();
}

}  // namespace

TEST(BagSources, TwistMessagesFuseLikeTheOdometryTheyCameFrom) {
  const BagFusionRun original = fuse_bag(read_bag(kTest2Bag), rl_config());
  Bag bag = read_bag(kTest2Bag);
  const uint32_t twist = add_connection(bag, "/wheel_twist", "geometry_msgs/TwistWithCovarianceStamped");
  std::vector<BagMessage> extra;
  for (const BagMessage* m : bag.on_topic(kOdom)) {
    const ros::Odometry o = ros::decode_odometry(m->data);
    ros::TwistWithCovarianceStamped t;
    t.header = o.header;
    t.header.frame_id = o.child_frame_id;
    t.linear = o.linear;
    t.angular = o.angular;
    t.covariance = o.twist_covariance;
    extra.push_back({twist, m->t_record, ros::encode(t)});
  }
  insert_sorted(bag, extra);
  BagFusionConfig cfg = rl_config();
  BagSource src = cfg.odometry[0];
  src.topic = "/wheel_twist";
  cfg.twist.push_back(src);
  cfg.odometry.clear();
  test::TempDir dir;
  write_bag(dir.file("twist.bag"), bag);
  const BagFusionRun run = fuse_bag(read_bag(dir.file("twist.bag")), cfg);
  ASSERT_EQ(run.filtered.size(), original.filtered.size());
  double gap = 0;
  for (std::size_t k = 0; k < run.filtered.size(); ++k) gap = std::max(gap, (run.filtered[k].p - original.filtered[k].p).norm());
  EXPECT_LT(gap, 1e-9) << "twist messages must fuse as the odometry's twist does";
}

TEST(BagSources, HedgehogFixesAndRangesPullABiasedRunBackOntoTheTrack) {
  const Trajectory truth = fuse_bag(read_bag(kTest2Bag), rl_config()).filtered;
  const BagFusionRun biased = fuse_bag(biased_bag(), rl_config());
  const double gap_biased = final_gap(truth, biased);

  // Marvelmind paired beacons 0.1 m ahead of base_link, axis across the robot, at 10 Hz.
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(0.1, 0.0, 0.3);
  mount.linear() = quat_from_rpy(0, 0, kPi / 2).toRotationMatrix();
  Bag with_ips = biased_bag();
  const uint32_t hedge = add_connection(with_ips, "/hedge_pos_ang", "marvelmind_nav/hedge_pos_ang", ros::hedge_pos_definition(true));
  Rng rng(1, "bag_hedge");
  std::vector<BagMessage> extra;
  long invalid = 0;
  for (std::size_t k = 0; k < truth.size(); k += 5) {
    const Eigen::Isometry3d T = pose_at(truth, k) * mount;
    ros::HedgePos h;
    h.address = 5;
    h.timestamp_ms = static_cast<int64_t>(k * 20);
    h.x_m = T.translation().x() + rng.normal(0, 0.02);
    h.y_m = T.translation().y() + rng.normal(0, 0.02);
    h.z_m = T.translation().z();
    h.angle_deg = (yaw_from_quat(truth[k].q) + kPi / 2 + rng.normal(0, 0.03)) * 180.0 / kPi;
    h.flags = (k / 5) % 50 == 7 ? 0x01 : 0x02;
    invalid += h.flags & 0x01;
    extra.push_back({hedge, truth[k].t, ros::encode(h)});
  }
  insert_sorted(with_ips, extra);
  BagFusionConfig cfg = rl_config();
  BagSource ips;
  ips.topic = "/hedge_pos_ang";
  ips.config[kRlX] = ips.config[kRlY] = ips.config[kRlYaw] = true;
  ips.T_base_sensor = mount;
  ips.noise_m = 0.02;
  ips.heading_noise_rad = 0.03;
  cfg.ips.push_back(ips);
  const BagFusionRun with_fixes = fuse_bag(with_ips, cfg);
  EXPECT_EQ(with_fixes.ips_invalid, invalid);

  // UWB-style: four anchors in /tf_static, a Range message to each at 10 Hz, 1.5 cm noise.
  Bag with_ranges = biased_bag();
  const uint32_t tf = add_connection(with_ranges, "/tf_static", "tf2_msgs/TFMessage");
  const uint32_t range = add_connection(with_ranges, "/uwb", "sensor_msgs/Range");
  const Eigen::Vector3d anchors[4] = {{-5, -5, 2}, {15, -5, 2}, {15, 15, 2}, {-5, 15, 2}};
  ros::TfMessage statics;
  for (int a = 0; a < 4; ++a) {
    ros::TransformStamped t;
    t.header.frame_id = "odom";
    t.child_frame_id = "anchor" + std::to_string(a);
    t.translation = anchors[a];
    statics.transforms.push_back(t);
  }
  extra = {{tf, truth.front().t, ros::encode(statics)}};
  for (std::size_t k = 0; k < truth.size(); k += 5) {
    for (int a = 0; a < 4; ++a) {
      ros::Range r;
      r.header.stamp = truth[k].t;
      r.header.frame_id = "anchor" + std::to_string(a);
      r.min_range = 0.1f;
      r.max_range = 50.0f;
      r.range = static_cast<float>((truth[k].p - anchors[a]).norm() + rng.normal(0, 0.015));
      extra.push_back({range, truth[k].t, ros::encode(r)});
    }
  }
  insert_sorted(with_ranges, extra);
  BagFusionConfig rcfg = rl_config();
  BagSource uwb;
  uwb.topic = "/uwb";
  uwb.config[kRlX] = uwb.config[kRlY] = true;
  uwb.noise_m = 0.015;
  rcfg.range.push_back(uwb);
  const BagFusionRun with_uwb = fuse_bag(with_ranges, rcfg);

  const double gap_fixes = final_gap(truth, with_fixes), gap_ranges = final_gap(truth, with_uwb);
  std::printf("final gap to the unbiased run: %.3f m biased odometry, %.3f m with hedge_pos_ang, %.3f m with ranges\n",
              gap_biased, gap_fixes, gap_ranges);
  // Measured: 0.286 m biased, 0.005 m with the fixes, 0.011 m with the ranges.
  EXPECT_GT(gap_biased, 0.2);
  EXPECT_LT(gap_fixes, 0.1 * gap_biased);
  EXPECT_LT(gap_ranges, 0.1 * gap_biased);

  // An anchor the bag does not place is an error naming it.
  rcfg.world_frame = "map";
  const std::string e = test::error_of<Error>([&] { fuse_bag(with_ranges, rcfg); });
  EXPECT_NE(e.find("anchor frame 'anchor"), std::string::npos) << e;
}

TEST(BagSources, AHedgehogMessageOfAnotherLayoutIsRefused) {
  Bag bag = read_bag(kTest2Bag);
  const uint32_t hedge = add_connection(bag, "/hedge_pos_ang", "marvelmind_nav/hedge_pos_ang",
                                        "uint8 address\nint32 timestamp_ms\nfloat64 x_m\n");
  ros::HedgePos h;
  h.angle_deg = 0.0;
  insert_sorted(bag, {{hedge, bag.messages.front().t_record + 1.0, ros::encode(h)}});
  BagFusionConfig cfg = rl_config();
  BagSource ips;
  ips.topic = "/hedge_pos_ang";
  ips.config[kRlX] = ips.config[kRlY] = true;
  cfg.ips.push_back(ips);
  const std::string e = test::error_of<Error>([&] { fuse_bag(bag, cfg); });
  EXPECT_NE(e.find("/hedge_pos_ang: the recorded message definition has 'int32 timestamp_ms'"), std::string::npos) << e;
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {
namespace {
/// A pose message of base_link at truth[k], in frame `frame` whose pose in odom is T_odom_frame.
BagMessage pose_message(uint32_t connection, const Trajectory& truth, std::size_t k, const std::string& frame,
                        const Eigen::Isometry3d& T_odom_frame) {
  const Eigen::Isometry3d T = T_odom_frame.inverse() * bag_test::pose_at(truth, k);
  ros::PoseWithCovarianceStamped p;
  p.header.stamp = truth[k].t;
  p.header.frame_id = frame;
  p.position = T.translation();
  p.orientation = Eigen::Quaterniond(T.linear());
  p.covariance.diagonal() << 4e-4, 4e-4, 1e-2, 1e-2, 1e-2, 1e-3;
  return {connection, truth[k].t, ros::encode(p)};
}
}  // namespace
}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

// A pose source in another frame (a visual odometry's own world, placed in odom by /tf_static) is
// taken into the estimate's world frame, as robot_localization does through tf; without the
// transform it is skipped and counted, never fused as if it were in odom.
TEST(BagSources, APoseInAnotherFrameIsTakenThroughTfStaticOrSkipped) {
  using namespace bag_test;
  const Trajectory truth = fuse_bag(read_bag(test::kTest2Bag), rl_config()).filtered;
  const BagFusionRun biased = fuse_bag(biased_bag(), rl_config());
  Eigen::Isometry3d T_odom_vo = Eigen::Isometry3d::Identity();
  T_odom_vo.translation() = Eigen::Vector3d(2.0, -1.0, 0.0);
  T_odom_vo.linear() = quat_from_rpy(0, 0, 0.7).toRotationMatrix();
  auto with_poses = [&](bool place) {
    Bag bag = biased_bag();
    const uint32_t pose = add_connection(bag, "/vo/pose", "geometry_msgs/PoseWithCovarianceStamped");
    std::vector<BagMessage> extra;
    if (place) {
      const uint32_t tf = add_connection(bag, "/tf_static", "tf2_msgs/TFMessage");
      ros::TfMessage statics;
      ros::TransformStamped t;
      t.header.frame_id = "odom";
      t.child_frame_id = "vo_world";
      t.translation = T_odom_vo.translation();
      t.rotation = Eigen::Quaterniond(T_odom_vo.linear());
      statics.transforms.push_back(t);
      extra.push_back({tf, truth.front().t, ros::encode(statics)});
    }
    for (std::size_t k = 0; k < truth.size(); k += 10) extra.push_back(pose_message(pose, truth, k, "vo_world", T_odom_vo));
    insert_sorted(bag, extra);
    BagFusionConfig cfg = rl_config();
    BagSource src;
    src.topic = "/vo/pose";
    src.config[kRlX] = src.config[kRlY] = src.config[kRlYaw] = true;
    cfg.pose.push_back(src);
    return fuse_bag(bag, cfg);
  };
  const BagFusionRun placed = with_poses(true), unplaced = with_poses(false);
  const double gap_biased = final_gap(truth, biased), gap_placed = final_gap(truth, placed);
  std::printf("final gap to the unbiased run: %.3f m biased, %.3f m with the poses taken through /tf_static; "
              "without the transform %ld of %ld pose messages skipped\n",
              gap_biased, gap_placed, unplaced.pose_frame_unknown, unplaced.messages);
  EXPECT_LT(gap_placed, 0.1 * gap_biased);
  EXPECT_EQ(placed.pose_frame_unknown, 0);
  EXPECT_GT(unplaced.pose_frame_unknown, 100);
  EXPECT_EQ(unplaced.pose_frames_unknown.count("vo_world"), 1u);
  // Skipped: the run is the biased one, not one pulled 2 m aside.
  EXPECT_NEAR(final_gap(truth, unplaced), gap_biased, 1e-9);
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

// Live, a pose in a frame only the dynamic /tf places is looked up there at its stamp (the node
// gives its tf buffer); a stamp the lookup has nothing for is skipped.
TEST(BagSources, APoseInAFrameOnlyTheDynamicTfPlacesIsLookedUpAtItsStamp) {
  using namespace bag_test;
  const Trajectory truth = fuse_bag(read_bag(test::kTest2Bag), rl_config()).filtered;
  Bag bag = biased_bag();
  const uint32_t pose = add_connection(bag, "/map_pose", "geometry_msgs/PoseWithCovarianceStamped");
  // map -> odom moves: 1 m plus 1 cm per second along x.
  auto T_odom_map = [](double t) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = Eigen::Vector3d(1.0 + 0.01 * t, 0.5, 0.0);
    return T;
  };
  std::vector<BagMessage> extra;
  for (std::size_t k = 0; k < truth.size(); k += 10) extra.push_back(pose_message(pose, truth, k, "map", T_odom_map(truth[k].t)));
  insert_sorted(bag, extra);
  BagFusionConfig cfg = rl_config();
  BagSource src;
  src.topic = "/map_pose";
  src.config[kRlX] = src.config[kRlY] = src.config[kRlYaw] = true;
  cfg.pose.push_back(src);
  const double t_gap = truth[truth.size() / 2].t;
  long asked = 0;
  BagFusionStream stream(cfg);
  stream.set_transform_lookup([&](const std::string& target, const std::string& source,
                                  double t) -> std::optional<Eigen::Isometry3d> {
    ++asked;
    if (target != "odom" || source != "map" || std::abs(t - t_gap) < 1.0) return std::nullopt;  // A 2 s hole in /tf.
    return T_odom_map(t);
  });
  std::map<std::string, int> source_of;
  for (std::size_t i = 0; i < stream.sources().size(); ++i) source_of[stream.sources()[i].source->topic] = static_cast<int>(i);
  for (const BagMessage& m : bag.messages) {
    const BagConnection& c = bag.connections.at(m.connection);
    auto it = source_of.find(c.topic);
    if (it != source_of.end()) stream.push(it->second, {m.data, c.type, c.definition, m.t_record});
  }
  stream.flush();
  const BagFusionRun run = stream.summary();
  const double gap = (stream.state().head<2>() - truth.back().p.head<2>()).norm();
  std::printf("poses in map through the dynamic lookup: %ld lookups, %ld skipped in the /tf hole; final gap %.4f m\n", asked,
              run.pose_frame_unknown, gap);
  EXPECT_GT(asked, 300);
  EXPECT_GT(run.pose_frame_unknown, 5);
  EXPECT_LT(run.pose_frame_unknown, 30);
  EXPECT_LT(gap, 0.03);
}

}  // namespace fusionmap::fusion
