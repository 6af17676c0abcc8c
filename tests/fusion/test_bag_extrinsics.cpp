// Sensor mounting transforms on a real recording: test2.bag's IMU messages rewritten as an IMU
// mounted at a known T_base_imu would have read them (rotated, with the centripetal lever-arm
// term, frame "imu_link"), then fused with that transform from the config, or from a /tf_static
// message written into the bag, must land where the original does. Without the transform the
// run goes elsewhere, which shows the test can fail.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "fusion/extrinsics.hpp"
#include "io/ros_msgs.hpp"
#include "io/rosbag_writer.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

using test::kTest2Bag;
const std::string kImuTopic = "/imu/data";

Eigen::Isometry3d mount() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = quat_from_rpy(0.3, -0.2, 1.2).toRotationMatrix();
  T.translation() = Eigen::Vector3d(0.12, -0.05, 0.25);
  return T;
}

/// test2.bag with its IMU as one mounted at T would read it, optionally with /tf_static edges.
Bag rotated_bag(const Eigen::Isometry3d& T, const std::vector<ros::TransformStamped>& tf_static) {
  Bag bag = read_bag(kTest2Bag);
  uint32_t imu_conn = 0;
  for (const auto& [id, c] : bag.connections)
    if (c.topic == kImuTopic) imu_conn = id;
  for (BagMessage& m : bag.messages) {
    if (m.connection != imu_conn) continue;
    ros::Imu imu = imu_in_sensor(ros::decode_imu(m.data), T);
    imu.header.frame_id = "imu_link";
    m.data = ros::encode(imu);
  }
  if (!tf_static.empty()) {
    BagConnection c;
    c.id = 1000;
    c.topic = "/tf_static";
    c.type = "tf2_msgs/TFMessage";
    bag.connections[c.id] = c;
    ros::TfMessage msg;
    msg.transforms = tf_static;
    bag.messages.insert(bag.messages.begin(), BagMessage{c.id, bag.messages.front().t_record, ros::encode(msg)});
  }
  return bag;
}

ros::TransformStamped edge(const std::string& parent, const std::string& child, const Eigen::Isometry3d& T) {
  ros::TransformStamped t;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.translation = T.translation();
  t.rotation = Eigen::Quaterniond(T.linear());
  return t;
}

double max_gap(const Trajectory& a, const Trajectory& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) m = std::max(m, (a[i].p - b[i].p).norm());
  return m;
}

/// Through a file, as a user's bag would come.
Bag via_file(const Bag& bag) {
  test::TempDir dir;
  BagWriteOptions o;
  o.compression = "lz4";
  write_bag(dir.file("rotated.bag"), bag, o);
  return read_bag(dir.file("rotated.bag"));
}

}  // namespace

TEST(BagExtrinsics, ARotatedImuWithItsTransformLandsWhereTheOriginalDoes) {
  const BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  const BagFusionRun original = fuse_bag(read_bag(kTest2Bag), cfg);
  ASSERT_EQ(original.extrinsics.size(), 2u);
  EXPECT_EQ(original.extrinsics[1].source, "base_link itself");

  // 1. The transform in the config.
  const Bag rotated = via_file(rotated_bag(mount(), {}));
  BagFusionConfig with_key = cfg;
  with_key.imu[0].T_base_sensor = mount();
  const BagFusionRun from_config = fuse_bag(rotated, with_key);
  EXPECT_EQ(from_config.extrinsics[1].source, "config");
  EXPECT_EQ(from_config.extrinsics[1].frame, "imu_link");
  const double gap_config = max_gap(original.filtered, from_config.filtered);

  // 2. The transform only in /tf_static, as a chain of two edges through a mounting plate.
  Eigen::Isometry3d plate = Eigen::Isometry3d::Identity();
  plate.translation() = Eigen::Vector3d(0.05, 0.0, 0.1);
  plate.linear() = quat_from_rpy(0.0, 0.0, 0.4).toRotationMatrix();
  const Bag with_tf = via_file(rotated_bag(mount(), {edge("base_link", "plate", plate),
                                                     edge("plate", "imu_link", plate.inverse() * mount())}));
  const BagFusionRun from_tf = fuse_bag(with_tf, cfg);
  EXPECT_EQ(from_tf.extrinsics[1].source, "/tf_static");
  EXPECT_TRUE(from_tf.extrinsics[1].T_base_sensor.isApprox(mount(), 1e-12));
  const double gap_tf = max_gap(original.filtered, from_tf.filtered);

  // 3. No transform anywhere: the identity, said so, and the run goes elsewhere.
  const BagFusionRun none = fuse_bag(rotated, cfg);
  EXPECT_EQ(none.extrinsics[1].source, "identity (not found)");
  const double gap_none = (original.final_state.head<3>() - none.final_state.head<3>()).norm();

  std::printf("largest gap to the original run: %.2e m (config), %.2e m (/tf_static); final gap without the "
              "transform %.3f m\n", gap_config, gap_tf, gap_none);
  EXPECT_LT(gap_config, 0.01);
  EXPECT_LT(gap_tf, 0.01);
  EXPECT_GT(gap_none, 0.1);
}

TEST(BagExtrinsics, ImuAndOdometryTransformsInvertAndReadFromYaml) {
  ros::Imu m;
  m.orientation = quat_from_rpy(0.1, 0.2, -0.5);
  m.angular_velocity = {0.1, -0.3, 0.8};
  m.linear_acceleration = {0.5, 0.2, 9.7};
  m.angular_velocity_covariance = Eigen::Vector3d(1e-4, 2e-4, 3e-4).asDiagonal();
  const ros::Imu back = imu_in_base(imu_in_sensor(m, mount()), mount());
  EXPECT_NEAR(back.orientation.angularDistance(m.orientation), 0.0, 1e-12);
  EXPECT_TRUE(back.angular_velocity.isApprox(m.angular_velocity, 1e-12));
  EXPECT_TRUE(back.linear_acceleration.isApprox(m.linear_acceleration, 1e-12));
  EXPECT_TRUE(back.angular_velocity_covariance.isApprox(m.angular_velocity_covariance, 1e-12));

  // Odometry of a point 0.3 m ahead of base_link on a robot turning in place at 1 rad/s: that
  // point moves at 0.3 m/s sideways, base_link does not move.
  ros::Odometry o;
  o.child_frame_id = "front";
  o.position = {1.3, 0.0, 0.0};
  o.linear = {0.0, 0.3, 0.0};
  o.angular = {0.0, 0.0, 1.0};
  Eigen::Isometry3d front = Eigen::Isometry3d::Identity();
  front.translation() = Eigen::Vector3d(0.3, 0.0, 0.0);
  const ros::Odometry b = odometry_in_base(o, front);
  EXPECT_NEAR(b.linear.norm(), 0.0, 1e-12);
  EXPECT_NEAR(b.position.x(), 1.0, 1e-12);

  test::TempDir dir;
  test::write_file(dir.file("t.yaml"), "imu:\n  T_base_sensor: {xyz: [0.1, 0.2, 0.3], rpy: [0.0, 0.0, 1.5707963267948966]}\n");
  YamlReader r = YamlReader::from_file(dir.file("t.yaml"));
  YamlReader imu = r.child("imu");
  const auto T = read_T_base_sensor(imu);
  ASSERT_TRUE(T.has_value());
  EXPECT_TRUE(T->translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  EXPECT_TRUE((T->linear() * Eigen::Vector3d::UnitX()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));  // REP-103 yaw.
  test::write_file(dir.file("bad.yaml"), "imu:\n  T_base_sensor: {xyz: [0.1, 0.2, 0.3], ypr: [0, 0, 0]}\n");
  YamlReader rb = YamlReader::from_file(dir.file("bad.yaml"));
  YamlReader ib = rb.child("imu");
  const std::string e = test::error_of<Error>([&] { read_T_base_sensor(ib); });
  EXPECT_NE(e.find("imu.T_base_sensor.ypr"), std::string::npos) << e;
}

}  // namespace fusionmap::fusion
