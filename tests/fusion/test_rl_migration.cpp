// A robot_localization user's parameter files, loaded unchanged: robot_localization's own
// ekf_template.yaml and bag-test parameters, and Clearpath's Husky localization.yaml
// (tests/data/robot_localization/README.md). And the options they use, each against a result it
// must give: two_d_mode, _differential, _relative, per-part gates, topic names, all problems of a
// file at once.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config_checks.hpp"
#include "fusion/rl_params.hpp"
#include "io/ros_msgs.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

using test::kTest2Bag;

std::string rl_file(const std::string& name) {
  return std::string(FUSIONMAP_TEST_DATA_DIR) + "/robot_localization/" + name;
}

bool has_warning(const RlParams& p, const std::string& key) {
  for (const std::string& w : p.warnings)
    if (w.rfind(key + ":", 0) == 0) return true;
  return false;
}

Eigen::Isometry3d iso(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = p;
  return T;
}

/// A robot driving a circle (0.5 m/s, 0.5 rad/s) for 10 s, seen by a pose source at 20 Hz whose
/// frame is offset from the world by (3, -2) m and 1 rad: the bag and the poses it holds.
struct CircleBag {
  Bag bag;
  std::vector<Eigen::Isometry3d> truth;  ///< The poses the messages carry.
  std::vector<double> t;
};

CircleBag circle_bag() {
  CircleBag c;
  c.bag.connections[0] = BagConnection{0, "/pose", "geometry_msgs/PoseWithCovarianceStamped", "*", ""};
  const Eigen::Isometry3d offset = iso({3, -2, 0}, 1.0);
  for (int k = 0; k <= 200; ++k) {
    const double t = 100.0 + 0.05 * k, s = 0.05 * k;
    const Eigen::Isometry3d T = offset * iso({std::sin(0.5 * s), 1 - std::cos(0.5 * s), 0}, 0.5 * s);
    ros::PoseWithCovarianceStamped m;
    m.header.stamp = t;
    m.header.frame_id = "odom";
    m.position = T.translation();
    m.orientation = Eigen::Quaterniond(T.linear());
    m.covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
    c.bag.messages.push_back({0, t, ros::encode(m)});
    c.truth.push_back(T);
    c.t.push_back(t);
  }
  return c;
}

RlParams circle_params(const std::string& mode) {
  return read_rl_params(YAML::Load("two_d_mode: true\nfrequency: 20\npose0: /pose\n"
                                   "pose0_config: [true, true, false, false, false, true, false, false, false, false, "
                                   "false, false, false, false, false]\n" +
                                   mode),
                        "/circle");
}

/// The run's final pose against `expected` (position m, yaw rad).
std::pair<double, double> final_error(const BagFusionRun& run, const Eigen::Isometry3d& expected) {
  const Vec<15>& x = run.final_state;
  const double dp = (x.head<2>() - expected.translation().head<2>()).norm();
  const double dyaw = std::abs(wrap_angle(x[kRlYaw] - std::atan2(expected(1, 0), expected(0, 0))));
  return {dp, dyaw};
}

}  // namespace

TEST(RlMigration, RobotLocalizationsTemplateLoadsUnchanged) {
  const RlParams p = read_rl_params_file(rl_file("ekf_template.yaml"));
  const BagFusionConfig& c = p.fusion;
  EXPECT_EQ(c.frequency, 30.0);
  EXPECT_EQ(c.sensor_timeout, 0.1);
  ASSERT_EQ(c.odometry.size(), 2u);
  ASSERT_EQ(c.pose.size(), 1u);
  ASSERT_EQ(c.twist.size(), 1u);
  ASSERT_EQ(c.imu.size(), 1u);
  EXPECT_EQ(c.odometry[0].topic, "/example/odom") << "relative names resolve in the node's namespace";
  EXPECT_EQ(c.odometry[0].part_rejection_threshold[0], 5.0);
  EXPECT_EQ(c.odometry[0].part_rejection_threshold[1], 1.0);
  EXPECT_TRUE(c.odometry[1].relative);
  EXPECT_TRUE(c.pose[0].differential);
  EXPECT_EQ(c.pose[0].part_rejection_threshold[0], 2.0);
  EXPECT_EQ(c.twist[0].part_rejection_threshold[1], 2.0);
  EXPECT_TRUE(c.imu[0].relative);
  EXPECT_EQ(c.imu[0].part_rejection_threshold, (std::array<double, 3>{0.8, 0.8, 0.8}));
  EXPECT_EQ(p.node.queue_size, (std::vector<int>{2, 2, 5, 5, 3})) << "odometry, imu, pose, twist";
  EXPECT_EQ(c.process_noise_covariance.size(), 225u) << "the full matrix, as written";
  EXPECT_EQ(covariance_matrix(c.process_noise_covariance).diagonal(),
            covariance_matrix(rl_default_process_noise()).diagonal());
  EXPECT_TRUE(p.defaults.empty());
  // Accepted, with what differs said once: the control input.
  EXPECT_TRUE(has_warning(p, "use_control"));
  EXPECT_EQ(p.warnings.size(), 1u) << fmt::format("{}", fmt::join(p.warnings, "\n"));
}

TEST(RlMigration, RobotLocalizationsOwnBagTestPassesOnItsCriterion) {
  const std::string path = rl_file("test_ekf_localization_node_bag2.yaml");
  try {
    read_rl_params_file(path);
    ADD_FAILURE() << "a ROS 2 file of two nodes needs the node named";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("test_ekf_localization_node_bag2_pose"), std::string::npos) << e.what();
  }
  const RlParams p = read_rl_params_file(path, "test_ekf_localization_node_bag2_ekf");
  EXPECT_TRUE(p.warnings.empty()) << fmt::format("{}", fmt::join(p.warnings, "\n"));
  const BagFusionRun run = fuse_bag(read_bag(kTest2Bag, bag_fusion_topics(p.fusion)), p.fusion);
  // That file's own pass criterion: within 0.1383 m of (1.0206, 3.4292, 0.7419).
  const double gap = (run.final_state.head<3>() - Eigen::Vector3d(1.0206, 3.4292, 0.7419)).norm();
  EXPECT_LT(gap, 0.1383);
  std::printf("robot_localization's bag2 test parameters on test2.bag: final position %.4f m from its reference\n",
              gap);
}

TEST(RlMigration, HuskyLocalizationLoadsUnchangedAndStaysInThePlane) {
  RlParams p = read_rl_params_file(rl_file("husky_localization.yaml"));
  BagFusionConfig& c = p.fusion;
  EXPECT_TRUE(c.two_d_mode);
  ASSERT_EQ(c.odometry.size(), 1u);
  ASSERT_EQ(c.imu.size(), 1u);
  EXPECT_EQ(c.odometry[0].topic, "/husky_velocity_controller/odom");
  EXPECT_EQ(c.imu[0].topic, "/imu/data");
  EXPECT_TRUE(c.imu[0].differential);
  EXPECT_EQ(p.defaults.size(), 2u) << "no covariances given: robot_localization's";
  EXPECT_TRUE(p.node.predict_to_current_time);
  EXPECT_TRUE(p.warnings.empty()) << fmt::format("{}", fmt::join(p.warnings, "\n"));
  // On the Jackal's test2.bag, its wheel topic remapped (the bag climbs 0.74 m on a ramp).
  c.odometry[0].topic = "/jackal_velocity_controller/odom";
  const BagFusionRun run = fuse_bag(read_bag(kTest2Bag, bag_fusion_topics(c)), c);
  EXPECT_TRUE(run.health.ok());
  double worst_z = 0, worst_tilt = 0;
  for (const auto& pose : run.filtered) {
    worst_z = std::max(worst_z, std::abs(pose.p.z()));
    const Eigen::Vector3d rpy = rpy_from_quat(pose.q);
    worst_tilt = std::max({worst_tilt, std::abs(rpy.x()), std::abs(rpy.y())});
  }
  EXPECT_LT(worst_z, 1e-3);
  EXPECT_LT(worst_tilt, 1e-3);
  // The same file with two_d_mode off: the planar run must follow the 3D one's track in x, y.
  BagFusionConfig three_d = c;
  three_d.two_d_mode = false;
  const BagFusionRun run3 = fuse_bag(read_bag(kTest2Bag, bag_fusion_topics(three_d)), three_d);
  const double gap_xy = (run.final_state.head<2>() - run3.final_state.head<2>()).norm();
  std::printf("Husky localization.yaml on test2.bag: largest |z| %.2e m, tilt %.2e rad; final (%.3f, %.3f); with "
              "two_d_mode off (%.3f, %.3f, z %.3f): %.3f m apart in the plane\n",
              worst_z, worst_tilt, run.final_state[0], run.final_state[1], run3.final_state[0], run3.final_state[1],
              run3.final_state[2], gap_xy);
  EXPECT_LT(gap_xy, 0.5);
}

TEST(RlMigration, DifferentialAndRelativePosesFollowTheMotionNotTheFrame) {
  const CircleBag c = circle_bag();
  const Eigen::Isometry3d motion = c.truth.front().inverse() * c.truth.back();  // From the start, in its frame.
  // A differential source's first velocity comes with the second message: the filter starts there.
  const Eigen::Isometry3d motion_from_second = c.truth[1].inverse() * c.truth.back();
  // Absolute: the last pose as measured, offset and all.
  const auto [abs_p, abs_yaw] = final_error(fuse_bag(c.bag, circle_params("").fusion), c.truth.back());
  EXPECT_LT(abs_p, 0.01);
  EXPECT_LT(abs_yaw, 0.01);
  // Relative: the first message is the zero point.
  const BagFusionRun rel = fuse_bag(c.bag, circle_params("pose0_relative: true\n").fusion);
  const auto [rel_p, rel_yaw] = final_error(rel, motion);
  EXPECT_LT(rel_p, 0.01);
  EXPECT_LT(rel_yaw, 0.01);
  // Differential: fused as velocities in base_link, integrated from the initial state (0).
  const BagFusionRun diff = fuse_bag(c.bag, circle_params("pose0_differential: true\n").fusion);
  const auto [diff_p, diff_yaw] = final_error(diff, motion_from_second);
  EXPECT_LT(diff_p, 0.005);
  EXPECT_LT(diff_yaw, 0.005);
  EXPECT_NEAR(diff.final_state[kRlVx], 0.5, 0.01);
  EXPECT_NEAR(diff.final_state[kRlVyaw], 0.5, 0.01);
  std::printf("circle, final error absolute %.1e m / %.1e rad, relative %.1e m / %.1e rad, differential %.1e m / "
              "%.1e rad\n",
              abs_p, abs_yaw, rel_p, rel_yaw, diff_p, diff_yaw);
}

TEST(RlMigration, EachPartOfAMessageHasItsOwnGate) {
  RlParams p =
      read_rl_params_file(rl_file("test_ekf_localization_node_bag2.yaml"), "test_ekf_localization_node_bag2_ekf");
  BagSource& imu = p.fusion.imu[0];
  imu.part_rejection_threshold = {1e-9, kUnsetGate, kUnsetGate};  // Orientation: always out.
  const Bag bag = read_bag(kTest2Bag, bag_fusion_topics(p.fusion));
  const BagFusionRun run = fuse_bag(bag, p.fusion);
  const long messages = static_cast<long>(bag.on_topic(imu.topic).size());
  const SensorStats& s = run.stats[1];
  EXPECT_EQ(s.name, imu.topic);
  // Every orientation but the one that started the filter is gated; rates and accelerations pass.
  EXPECT_GE(s.rejected_gate, messages - 2);
  EXPECT_LE(s.rejected_gate, messages);
  EXPECT_GE(s.accepted, 2 * messages - 4);
}

TEST(RlMigration, EveryProblemOfAFileIsReportedAtOnce) {
  const char* text = R"(
frequency: fast
odom0: /odom
odom0_config: [true]
odom0_queue_size: 0
imu0: /imu
imu0_config: [false, false, false, true, true, true, false, false, false, true, true, true, false, false, false]
imu0_pose_rejection_threshold: -2
bogus_key: 1
)";
  try {
    read_rl_params(YAML::Load(text), "/n");
    ADD_FAILURE() << "five problems";
  } catch (const ConfigErrors& e) {
    EXPECT_EQ(e.problems().size(), 5u) << e.what();
    for (const char* key : {"frequency", "odom0_config", "odom0_queue_size", "imu0_pose_rejection_threshold",
                            "bogus_key"}) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + key + "'"), std::string::npos) << key << "\n" << e.what();
    }
  }
}

TEST(RlMigration, TopicNamesResolveAsRoscppDoes) {
  EXPECT_EQ(resolve_ros_name("/imu/data", "/robot/ekf"), "/imu/data");
  EXPECT_EQ(resolve_ros_name("imu/data", "/robot/ekf"), "/robot/imu/data");
  EXPECT_EQ(resolve_ros_name("imu/data", "/ekf"), "/imu/data");
  EXPECT_EQ(resolve_ros_name("~odom", "/robot/ekf"), "/robot/ekf/odom");
  EXPECT_EQ(resolve_ros_name("~/odom", "/robot/ekf"), "/robot/ekf/odom");
  EXPECT_EQ(resolve_ros_name("a//b/", "/ekf"), "/a/b");
  EXPECT_THROW(resolve_ros_name("imu data", "/ekf"), Error);
  EXPECT_THROW(resolve_ros_name("", "/ekf"), Error);
  EXPECT_THROW(resolve_ros_name("a~b", "/ekf"), Error);
}

}  // namespace fusionmap::fusion
