#include <gtest/gtest.h>

#include "core/error.hpp"
#include "fusion/config.hpp"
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
}

TEST(FusionConfig, InfiniteThresholdDisablesGate) {
  TempDir d;
  write_file(d.file("c.yaml"), "ips:\n  rejection_threshold: .inf\n");
  EXPECT_EQ(load_fusion_config(d.file("c.yaml")).ips.rejection_threshold, kNoGate);
}

}  // namespace fusionmap::fusion
