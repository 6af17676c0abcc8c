// robot_localization's own integration test, on its real Jackal recording: the final position must
// land within that test's tolerance (0.1383 m) of robot_localization's expected result.
#include <gtest/gtest.h>

#include <filesystem>
#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "io/ros_msgs.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {
using test::kTest2Bag;
}

TEST(RlBag, ReadsTopicsAndMessages) {
  const Bag bag = read_bag(kTest2Bag);
  EXPECT_EQ(bag.on_topic("/imu/data").size(), 3061u);
  EXPECT_EQ(bag.on_topic("/jackal_velocity_controller/odom").size(), 3060u);
  const ros::Imu imu = ros::decode_imu(bag.on_topic("/imu/data").front()->data);
  EXPECT_EQ(imu.header.frame_id, "base_link");
  EXPECT_NEAR(imu.header.stamp, 47.58, 0.05);
  EXPECT_NEAR(imu.orientation.norm(), 1.0, 1e-3);
  EXPECT_NEAR(imu.linear_acceleration.norm(), 9.8, 0.5);  // Gravity included.
  const ros::Odometry odom = ros::decode_odometry(bag.on_topic("/jackal_velocity_controller/odom").front()->data);
  // z, roll and pitch are unused: the README says their variances are 1e6.
  EXPECT_NEAR(odom.pose_covariance(2, 2), 1e6, 1.0);
  EXPECT_NEAR(odom.pose_covariance(3, 3), 1e6, 1.0);
}

TEST(RlBag, FinalPositionWithinRobotLocalizationTolerance) {
  const BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  const BagFusionRun run = fuse_bag(read_bag(kTest2Bag), cfg);
  const Eigen::Vector3d expected(1.0206, 3.4292, 0.7419);
  const Eigen::Vector3d got = run.final_state.head<3>();
  std::printf("final position (%.4f, %.4f, %.4f), %.4f m from robot_localization's\n", got.x(), got.y(), got.z(),
              (got - expected).norm());
  EXPECT_LT((got - expected).norm(), 0.1383);
  EXPECT_NEAR(run.final_time, 108.78, 0.01);
  EXPECT_GT(run.filtered.size(), 3000u);  // 50 Hz over 61 s.
  EXPECT_TRUE(run.final_state.allFinite());
  EXPECT_TRUE(run.health.ok()) << run.health.events.size() << " health failures";
}

// The 3D path runs the state checks (fusion/health.hpp) too: with a speed limit below the
// Jackal's, test2.bag fails them, once per unhealthy stretch, and the outputs are counted.
TEST(RlBag, TheStateChecksRunOnTheThreeDimensionalPath) {
  BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  cfg.health.max_speed_mps = 0.1;
  const BagFusionRun run = fuse_bag(read_bag(kTest2Bag), cfg);
  ASSERT_FALSE(run.health.events.empty());
  EXPECT_EQ(run.health.events.front().issue, HealthIssue::kSpeed);
  EXPECT_GT(run.health.unhealthy_outputs, 0);
  EXPECT_LT(run.health.events.size(), run.filtered.size() / 10) << "an event per stretch, not per measurement";
  std::printf("speed limit 0.1 m/s: %zu failures, %ld of %zu outputs unhealthy\n", run.health.events.size(),
              run.health.unhealthy_outputs, run.filtered.size());
}

namespace {
/// Byte offset of sensor_msgs/Imu's orientation in a serialised message: after the header (seq,
/// stamp, frame_id as a length-prefixed string).
std::size_t imu_orientation_offset(const std::vector<uint8_t>& data) {
  uint32_t len = 0;
  std::memcpy(&len, data.data() + 12, 4);
  return 16 + len;
}
}  // namespace

// sensor_msgs/Imu with orientation_covariance[0] = -1 has no orientation (its quaternion is all
// zeros). The orientation is not fused; the rates and the accelerations still are, gravity coming
// off through the filter's own roll and pitch. test2.bag's IMU, with its orientation taken out.
TEST(RlBag, ImuWithoutOrientationStillFusesRatesAndAccelerations) {
  Bag bag = read_bag(kTest2Bag);
  uint32_t imu_connection = 0;
  for (const auto& [id, c] : bag.connections)
    if (c.topic == "/imu/data") imu_connection = id;
  for (BagMessage& msg : bag.messages) {
    if (msg.connection != imu_connection) continue;
    const std::size_t at = imu_orientation_offset(msg.data);
    std::fill(msg.data.begin() + at, msg.data.begin() + at + 32, 0);  // Quaternion (0, 0, 0, 0).
    const double minus_one = -1.0;
    std::memcpy(msg.data.data() + at + 32, &minus_one, 8);             // orientation_covariance[0].
  }
  ASSERT_NEAR(ros::decode_imu(bag.on_topic("/imu/data").front()->data).orientation_covariance(0, 0), -1.0, 0.0);
  const BagFusionConfig cfg = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  const BagFusionRun run = fuse_bag(bag, cfg);
  const SensorStats& imu = run.stats[1];
  std::printf("IMU without orientation: %ld parts absent; accepted %ld, rejected %ld (gate) + %ld (other); "
              "final position (%.3f, %.3f, %.3f), roll %.3f pitch %.3f rad, az %.3f m/s^2\n",
              run.absent_imu_parts, imu.accepted, imu.rejected_gate, imu.rejected_other, run.final_state[0],
              run.final_state[1], run.final_state[2], run.final_state[Full3DState::kRoll],
              run.final_state[Full3DState::kPitch], run.final_state[Full3DState::kAz]);
  EXPECT_EQ(run.absent_imu_parts, 3061);
  // Rates and accelerations, not the orientation (the first message may start the filter).
  EXPECT_GE(imu.accepted, 2 * 3061 - 2);
  EXPECT_LE(imu.accepted, 2 * 3061);
  EXPECT_EQ(imu.rejected_other, 0);
  EXPECT_TRUE(run.final_state.allFinite());
  // Gravity is off (it would leave az near 9.8); roll and pitch stay near the level the run with
  // orientation reaches (-0.06, 0.03 rad); yaw and position drift, with nothing to hold yaw.
  EXPECT_LT(std::abs(run.final_state[Full3DState::kAz]), 0.2) << "gravity was not removed";
  EXPECT_LT(std::abs(run.final_state[Full3DState::kRoll]), 0.1);
  EXPECT_LT(std::abs(run.final_state[Full3DState::kPitch]), 0.1);
}

TEST(RlBag, BadFilesGiveNamedErrors) {
  test::TempDir d;
  test::write_file(d.file("not.bag"), "#ROSBAG V1.2\n");
  EXPECT_NE(test::error_of<Error>([&] { read_bag(d.file("not.bag")); }).find("not a ROS bag 2.0 file"), std::string::npos);
  std::ifstream in(kTest2Bag, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  // A bag cut short is read to its last whole record; the rest is counted (tests/io/test_rosbag_write.cpp
  // has the multi-chunk case).
  test::write_file(d.file("cut.bag"), bytes.substr(0, 20000));
  const Bag cut = read_bag(d.file("cut.bag"));
  // What follows the version line and the bag header record (4096 bytes of fields and padding, plus
  // their two lengths) is the first chunk, which the cut leaves incomplete.
  EXPECT_EQ(cut.truncated_bytes, static_cast<long>(20000 - 13 - 4104));
  EXPECT_TRUE(cut.messages.empty());
  EXPECT_NE(test::error_of<Error>([&] { read_bag(d.file("none.bag")); }).find("file not found"), std::string::npos);
  std::vector<uint8_t> short_msg(10, 0);
  EXPECT_NE(test::error_of<Error>([&] { ros::decode_imu(short_msg); }).find("truncated"), std::string::npos);
}

}  // namespace fusionmap::fusion
