// robot_localization's parameter names read into the bag fusion config (the ROS node's input).
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/error.hpp"
#include "fusion/config.hpp"
#include "fusion/config_checks.hpp"
#include "fusion/rl_params.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

namespace {

using test::kTest2Bag;

RlParams from_text(const std::string& text) { return read_rl_params(YAML::Load(text), "/fusionmap_node"); }

const char* kMinimal = R"(
process_noise_covariance: [0.03, 0.03, 0.4, 0.03, 0.03, 0.06, 0.025, 0.025, 0.05, 0.002, 0.002, 0.004, 0.01, 0.01, 0.01]
initial_estimate_covariance: [1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9, 1e-9]
odom0: /odom
odom0_config: [false, false, false, false, false, false, true, true, true, false, false, true, false, false, false]
)";

std::string error_of(const std::string& extra) {
  try {
    from_text(std::string(kMinimal) + extra);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(RlParams, TheTest2ParametersGiveTheSameFilterAsTheBagConfig) {
  const RlParams p = read_rl_params(YAML::LoadFile(builtin_config_path("fusionmap_node_test2.yaml")), "test2");
  const BagFusionConfig ours = load_bag_fusion_config(builtin_config_path("robot_localization_test2.yaml"));
  EXPECT_EQ(p.fusion.frequency, ours.frequency);
  EXPECT_EQ(p.fusion.process_noise_covariance, ours.process_noise_covariance);
  EXPECT_EQ(p.fusion.odometry.size(), 1u);
  EXPECT_EQ(p.fusion.imu.size(), 1u);
  EXPECT_EQ(p.fusion.imu[0].config, ours.imu[0].config);
  EXPECT_EQ(p.node.queue_size, (std::vector<int>{200, 200}));
  const Bag bag = read_bag(kTest2Bag);
  const BagFusionRun a = fuse_bag(bag, p.fusion), b = fuse_bag(bag, ours);
  EXPECT_EQ(a.final_state, b.final_state);
  EXPECT_EQ(a.filtered.size(), b.filtered.size());
}

TEST(RlParams, DefaultsAndRobotLocalizationLayouts) {
  // The full 15 x 15 matrix robot_localization's templates use, diagonal only.
  std::string full = "process_noise_covariance: [";
  for (int i = 0; i < 225; ++i) full += (i ? ", " : "") + std::string(i % 16 == 0 ? "0.5" : "0");
  full += "]\n";
  std::string text = kMinimal;
  text.replace(text.find("process_noise_covariance"), text.find('\n', text.find("process_noise")) + 1 -
                                                          text.find("process_noise_covariance"), full);
  const RlParams p = from_text(text + "publish_acceleration: true\nimu0: /imu\nimu0_config: [false, false, false, true, "
                                      "true, true, false, false, false, true, true, true, true, true, true]\n"
                                      "imu0_twist_rejection_threshold: 3\nimu0_pose_rejection_threshold: 3\n");
  const Mat<15> Q = covariance_matrix(p.fusion.process_noise_covariance);
  EXPECT_EQ(Q, Mat<15>::Identity() * 0.5);
  EXPECT_EQ(p.node.odom_frame, "odom");
  EXPECT_EQ(p.fusion.world_frame, "odom");
  EXPECT_TRUE(p.node.publish_tf);
  EXPECT_EQ(p.node.queue_size, (std::vector<int>{10, 10}));
  ASSERT_EQ(p.warnings.size(), 1u);
  EXPECT_EQ(p.warnings[0].rfind("publish_acceleration: true: ", 0), 0u) << p.warnings[0];
  EXPECT_EQ(p.fusion.imu[0].part_rejection_threshold[0], 3.0);
  EXPECT_EQ(p.fusion.imu[0].part_rejection_threshold[1], 3.0);
  EXPECT_TRUE(std::isnan(p.fusion.imu[0].part_rejection_threshold[2])) << "not given: the source's (no gate)";
}

TEST(RlParams, BadParametersAreNamedErrors) {
  EXPECT_NE(error_of("odom0_confg: [true]\n").find("odom0_confg"), std::string::npos);
  EXPECT_NE(error_of("odom2: /gap\n").find("odom2"), std::string::npos) << "odom1 is missing: odom2 is unknown";
  EXPECT_NE(error_of("two_d_mode: maybe\n").find("two_d_mode"), std::string::npos);
  EXPECT_NE(error_of("odom0_differential: 3\n").find("odom0_differential"), std::string::npos);
  EXPECT_NE(error_of("control_config: [true, false]\n").find("control_config"), std::string::npos);
  EXPECT_NE(error_of("world_frame: elsewhere\n").find("world_frame"), std::string::npos);
  EXPECT_NE(error_of("map_frame: odom\n").find("map_frame"), std::string::npos) << "map and odom must differ";
  EXPECT_EQ(error_of("world_frame: map\n"), "no error") << "robot_localization's map-frame node";
  EXPECT_NE(error_of("frequency: 0\n").find("frequency"), std::string::npos);
  EXPECT_NE(error_of("odom0_queue_size: 0\n").find("odom0_queue_size"), std::string::npos);
  EXPECT_NE(error_of("odom0_twist_rejection_threshold: -1\n").find("odom0_twist_rejection_threshold"),
            std::string::npos);
  EXPECT_NE(error_of("bogus_key: 1\n").find("bogus_key"), std::string::npos);
  std::string text = std::string(kMinimal);
  // A full matrix: symmetric and positive definite is taken as it is; asymmetric is refused.
  auto with_p0 = [&](double a01, double a10) {
    std::string q = "initial_estimate_covariance: [";
    for (int i = 0; i < 225; ++i) {
      q += (i ? ", " : "") + (i == 1 ? fmt::format("{}", a01) : i == 15 ? fmt::format("{}", a10) : i % 16 ? "0" : "1");
    }
    const std::size_t at = text.find("initial_estimate_covariance");
    return text.substr(0, at) + q + "]\n" + text.substr(text.find('\n', at) + 1);
  };
  const RlParams full = read_rl_params(YAML::Load(with_p0(0.1, 0.1)), "/n");
  EXPECT_EQ(covariance_matrix(full.fusion.initial_estimate_covariance)(1, 0), 0.1);
  try {
    read_rl_params(YAML::Load(with_p0(0.1, 0.2)), "/n");
    ADD_FAILURE() << "an asymmetric covariance must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("initial_estimate_covariance[1]"), std::string::npos) << e.what();
  }
  try {
    read_rl_params(YAML::Load(with_p0(2.0, 2.0)), "/n");
    ADD_FAILURE() << "a covariance that is not positive definite must be refused";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("positive definite"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_rl_params(YAML::Load("[1, 2]"), "/n"), ConfigError);
  const RlParams defaults = read_rl_params(YAML::Load(text.substr(text.find("odom0:"))), "/n");
  EXPECT_EQ(defaults.fusion.process_noise_covariance, rl_default_process_noise()) << "robot_localization's default";
  EXPECT_EQ(defaults.fusion.initial_estimate_covariance, std::vector<double>(15, 1e-9));
  EXPECT_EQ(defaults.defaults.size(), 2u);
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {

TEST(RlParams, FilesHoldOneNodeOrADumpOfSeveral) {
  const std::string own = builtin_config_path("fusionmap_node_paper.yaml");
  const RlParams direct = read_rl_params_file(own);
  ASSERT_EQ(direct.fusion.ips.size(), 1u);
  EXPECT_NEAR(direct.fusion.ips[0].T_base_sensor->translation().z(), 0.32, 1e-12);
  const std::string dir = ::testing::TempDir();
  // roslaunch --dump-params: full names, nested maps flattened with '/'.
  {
    std::ofstream f(dir + "/dump.yaml");
    f << "/other_node/frequency: 5\n/fusionmap_node/frequency: 10\n"
         "/fusionmap_node/process_noise_covariance: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
         "/fusionmap_node/initial_estimate_covariance: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
         "/fusionmap_node/ips0: /hedge_pos_a\n/fusionmap_node/ips0_T_base_sensor/xyz: [-0.05, 0, 0.32]\n"
         "/fusionmap_node/ips0_T_base_sensor/rpy: [0, 0, 0]\n";
  }
  const RlParams dumped = read_rl_params_file(dir + "/dump.yaml", "/fusionmap_node");
  EXPECT_EQ(dumped.fusion.frequency, 10.0);
  EXPECT_NEAR(dumped.fusion.ips[0].T_base_sensor->translation().x(), -0.05, 1e-12);
  // rosparam dump: nested by namespace.
  {
    std::ofstream f(dir + "/nested.yaml");
    f << "robot:\n  fusionmap_node:\n    frequency: 20\n"
         "    process_noise_covariance: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
         "    initial_estimate_covariance: [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n"
         "    imu0: /imu\n    imu0_config: [false, false, false, false, false, false, false, false, false, false, "
         "false, true, false, false, false]\n";
  }
  EXPECT_EQ(read_rl_params_file(dir + "/nested.yaml", "/robot/fusionmap_node").fusion.frequency, 20.0);
  EXPECT_THROW(read_rl_params_file(dir + "/nested.yaml", "/elsewhere"), ConfigError);
  // Found by fuzz_yaml: a dump whose key is a map, and keys that clash once nested.
  for (const char* bad : {"? {a: 1}\n: 2\n/fusionmap_node/frequency: 10\n",
                          "/fusionmap_node/x: 1\n/fusionmap_node/x/y: 2\n"}) {
    {
      std::ofstream f(dir + "/bad.yaml");
      f << bad;
    }
    EXPECT_THROW(read_rl_params_file(dir + "/bad.yaml", "/fusionmap_node"), ConfigError) << bad;
  }
  EXPECT_THROW(read_rl_params_file(dir + "/missing.yaml"), Error);
}

}  // namespace fusionmap::fusion
