#include <gtest/gtest.h>

#include <fstream>

#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/config.hpp"
#include "fusion/runner.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"

namespace fusionmap::fusion {

using test::error_of;
using test::TempDir;
using test::write_file;

TEST(FusionConfig, ReferenceFileLoadsAndMatchesDefaults) {
  const FusionConfig f = load_fusion_config(builtin_config_path("paper_robot.yaml"));
  FusionConfig d = default_fusion_config();
  d.finalize();
  EXPECT_EQ(f.frequency, 10.0);
  EXPECT_TRUE(f.two_d_mode);
  EXPECT_EQ(f.process_noise_covariance, d.process_noise_covariance);
  EXPECT_EQ(f.initial_estimate_covariance, d.initial_estimate_covariance);
  EXPECT_EQ(f.ips.config, d.ips.config);
  EXPECT_EQ(f.wheels.config, d.wheels.config);
  EXPECT_EQ(f.imu.config, d.imu.config);
  EXPECT_EQ(f.ips.rejection_threshold, d.ips.rejection_threshold);
  EXPECT_EQ(f.ips.noise_m, d.ips.noise_m);
  EXPECT_EQ(f.imu.accel_noise_mps2, d.imu.accel_noise_mps2);
  EXPECT_EQ(f.imu.gyro_noise_radps, d.imu.gyro_noise_radps);
  EXPECT_EQ(f.imu.calibrate_at_rest_s, d.imu.calibrate_at_rest_s);
  EXPECT_EQ(f.imu.angular_acceleration_window_s, d.imu.angular_acceleration_window_s);
  EXPECT_EQ(f.wheels.vx_noise_mps, d.wheels.vx_noise_mps);
}

TEST(FusionConfig, ErrorsNameTheKey) {
  TempDir d;
  auto msg = [&](const std::string& text) {
    write_file(d.file("c.yaml"), text);
    return error_of<ConfigError>([&] { load_fusion_config(d.file("c.yaml")); });
  };
  EXPECT_NE(msg("frequncy: 10\n").find("'frequncy': unknown key"), std::string::npos);
  EXPECT_NE(msg("ips:\n  noise: 0.1\n").find("'ips.noise': unknown key"), std::string::npos);
  EXPECT_NE(msg("ips:\n  noise_m: -1\n").find("'ips.noise_m': must be > 0"), std::string::npos);
  EXPECT_NE(msg("ips:\n  config: [true, true]\n").find("'ips.config': must list 15"), std::string::npos);
  EXPECT_NE(msg("wheels:\n  config: [true,false,false,false,false,false,true,false,false,false,false,false,false,false,false]\n")
                .find("'x' is not something this sensor measures"),
            std::string::npos);
  EXPECT_NE(msg("process_noise_covariance: [1, 2]\n").find("needs 10 values"), std::string::npos);
  EXPECT_NE(msg("initial_estimate_covariance: [1, 1, 1, 1, 0, 1, 1, 1, 1, 1]\n").find("initial_estimate_covariance[4]"),
            std::string::npos);
  EXPECT_NE(msg("frequency: fast\n").find("'frequency': must be a number"), std::string::npos);
  EXPECT_NE(msg("ips:\n  rejection_threshold: -2\n").find("'ips.rejection_threshold'"), std::string::npos);
  EXPECT_NE(msg("initial_state: [0, 0, .nan, 0, 0, 0, 0, 0, 0, 0]\n").find("'initial_state[2]': must be finite"),
            std::string::npos);
  EXPECT_NE(msg("max_time_jump: 0\n").find("'max_time_jump'"), std::string::npos);
  EXPECT_NE(msg("imu:\n  angular_acceleration_window_s: -0.05\n").find("'imu.angular_acceleration_window_s': must be"),
            std::string::npos);
  EXPECT_NE(msg("imu:\n  angular_acceleration_window_s: .inf\n").find("'imu.angular_acceleration_window_s': must be"),
            std::string::npos);
  EXPECT_NE(msg("imu:\n  config: [false,false,false,false,false,false,false,false,false,false,false,false,false,false,false]\n")
                .find("'imu.config': selects no variable"),
            std::string::npos);
}

namespace {
/// robot_localization_test2.yaml with one line replaced (or appended when `from` is empty).
std::string bag_config_with(const std::string& from, const std::string& to) {
  std::ifstream in(builtin_config_path("robot_localization_test2.yaml"));
  std::string text((std::istreambuf_iterator<char>(in)), {});
  if (from.empty()) return text + to + "\n";
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}
}  // namespace

// The bag config is validated as the planar one is: every bad value is an error naming its key.
TEST(BagFusionConfig, ErrorsNameTheKey) {
  TempDir d;
  auto msg = [&](const std::string& from, const std::string& to) {
    write_file(d.file("b.yaml"), bag_config_with(from, to));
    return error_of<ConfigError>([&] { load_bag_fusion_config(d.file("b.yaml")); });
  };
  write_file(d.file("ok.yaml"), bag_config_with("", ""));
  EXPECT_NO_THROW(load_bag_fusion_config(d.file("ok.yaml")));
  EXPECT_NE(msg("[0.03, 0.03, 0.4,", "[0.03, 0.03, -0.4,").find("'process_noise_covariance[2]': must be finite and >= 0"),
            std::string::npos);
  EXPECT_NE(msg("initial_estimate_covariance: [1e-9,", "initial_estimate_covariance: [.nan,")
                .find("'initial_estimate_covariance[0]'"),
            std::string::npos);
  EXPECT_NE(msg("initial_estimate_covariance: [1e-9,", "initial_estimate_covariance: [0,")
                .find("'initial_estimate_covariance[0]': must be finite and > 0"),
            std::string::npos);
  EXPECT_NE(msg("history_length: 0.5", "history_length: -1").find("'history_length': must be in [0, 60] s"),
            std::string::npos);
  EXPECT_NE(msg("frequency: 50", "frequency: 0").find("'frequency'"), std::string::npos);
  EXPECT_NE(msg("sensor_timeout: 0.1", "sensor_timeout: -0.1").find("'sensor_timeout'"), std::string::npos);
  EXPECT_NE(msg("gravitational_acceleration: 9.80665", "gravitational_acceleration: .inf")
                .find("'gravitational_acceleration'"),
            std::string::npos);
  EXPECT_NE(msg("initial_state: [0, 0,", "initial_state: [0, .inf,").find("'initial_state[1]': must be finite"),
            std::string::npos);
  EXPECT_NE(msg("    remove_gravitational_acceleration: true", "    remove_gravitational_acceleration: true\n    rejection_threshold: -3")
                .find("rejection_threshold': must be > 0"),
            std::string::npos);
  // An IMU does not measure position; a mask must select something; and it has 15 entries.
  EXPECT_NE(msg("config: [false, false, false, true, true, true, false, false, false, true, true, true, true, true, true]",
                "config: [true, false, false, true, true, true, false, false, false, true, true, true, true, true, true]")
                .find("'x' is not something this sensor measures"),
            std::string::npos);
  EXPECT_NE(msg("config: [false, false, false, false, false, false, true, true, true, false, false, true, false, false, false]",
                "config: [false, false, false, false, false, false, false, false, false, false, false, false, false, false, false]")
                .find("selects no variable"),
            std::string::npos);
  EXPECT_NE(msg("config: [false, false, false, false, false, false, true, true, true, false, false, true, false, false, false]",
                "config: [false, true]")
                .find("must list 15"),
            std::string::npos);
  EXPECT_NE(msg("", "bogus_key: 1").find("'bogus_key': unknown key"), std::string::npos);
}

TEST(FusionConfig, InfiniteThresholdDisablesGate) {
  TempDir d;
  write_file(d.file("c.yaml"), "ips:\n  rejection_threshold: .inf\n");
  EXPECT_EQ(load_fusion_config(d.file("c.yaml")).ips.rejection_threshold, kNoGate);
}

}  // namespace fusionmap::fusion

namespace fusionmap::fusion {
namespace {

// default_fusion_config() leaves the state vectors empty until finalize(); run_fusion finalises
// its own copy, so a config used straight away runs (it used to index an empty initial state).
TEST(Config, RunFusionTakesAConfigThatWasNotFinalised) {
  Scenario sc = load_scenario(resolve_scenario("stationary"));
  sc.duration_s = 5.0;
  const SimulationResult sim = simulate(sc, 1);
  const FusionConfig raw = default_fusion_config();
  ASSERT_TRUE(raw.initial_state.empty());
  const FusionRun run = run_fusion(sim.dataset, raw);
  EXPECT_GT(run.filtered.size(), 30u);
  EXPECT_TRUE(run.filtered.back().x.allFinite());
}

}  // namespace
}  // namespace fusionmap::fusion
