#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;
using test::write_file;

namespace {
Dataset small_dataset() {
  Dataset d;
  d.calibration.beacons = {{1, {0, 0, 2.5}}, {2, {6, 0, 2.5}}, {3, {6, 5, 2.5}}};
  d.calibration.p_hedge_in_base = {-0.05, 0.01, 0.3};
  d.calibration.T_base_imu.linear() = R_body_optical();
  d.calibration.T_base_imu.translation() = Eigen::Vector3d(0.1, 0.02, 0.2);
  for (int i = 0; i < 20; ++i) {
    const double t = 0.1 * i;
    d.ips.push_back({t + 0.08, {1.0 + 0.01 * i, 2.0, 0.3}, static_cast<uint8_t>(i == 3 ? 3 : 2), 5, 0.08});
    d.ips_ranges.push_back({t + 0.08, 0.08, 1, 2.5 + 0.01 * i, i != 4});
    d.wheels.push_back({t, 10 * i, 11 * i});
    d.imu.push_back({t, ImuKind::kGyro, {0.001 * i, -0.002, 0.003}});
    d.imu.push_back({t + 0.001, ImuKind::kAccel, {0.1, -9.8, 0.2 * i}});
    d.groundtruth.push_back({t, {1.0 + 0.01 * i, 2.0, 0.0}, Eigen::Quaterniond::Identity()});
    d.groundtruth_twist.push_back({t, 0.1, 0.0, 0.01 * i, 0.0, 0.001});
  }
  return d;
}
}  // namespace

TEST(Dataset, RoundTripEveryFile) {
  TempDir dir;
  const Dataset a = small_dataset();
  write_dataset(dir.str(), a);
  const Dataset b = read_dataset(dir.str());
  ASSERT_EQ(b.ips.size(), a.ips.size());
  ASSERT_EQ(b.ips_ranges.size(), a.ips_ranges.size());
  ASSERT_EQ(b.wheels.size(), a.wheels.size());
  ASSERT_EQ(b.imu.size(), a.imu.size());
  ASSERT_EQ(b.groundtruth.size(), a.groundtruth.size());
  ASSERT_EQ(b.groundtruth_twist.size(), a.groundtruth_twist.size());
  for (std::size_t i = 0; i < a.ips.size(); ++i) {
    EXPECT_NEAR(b.ips[i].t, a.ips[i].t, 1e-6);
    EXPECT_LT((b.ips[i].p_hedge_in_map - a.ips[i].p_hedge_in_map).norm(), 1e-4);
    EXPECT_EQ(b.ips[i].flags, a.ips[i].flags);
    EXPECT_EQ(b.ips[i].valid(), a.ips[i].valid());
    EXPECT_NEAR(b.ips[i].time_since_emission_s, 0.08, 1e-9);
    EXPECT_EQ(b.ips_ranges[i].valid, a.ips_ranges[i].valid);
    EXPECT_NEAR(b.ips_ranges[i].distance_m, a.ips_ranges[i].distance_m, 1e-4);
    EXPECT_EQ(b.wheels[i].left, a.wheels[i].left);
    EXPECT_EQ(b.wheels[i].right, a.wheels[i].right);
  }
  for (std::size_t i = 0; i < a.imu.size(); ++i) {
    EXPECT_EQ(b.imu[i].kind, a.imu[i].kind);
    EXPECT_LT((b.imu[i].v - a.imu[i].v).norm(), 1e-8);
  }
  EXPECT_EQ(b.calibration.beacons.size(), 3u);
  EXPECT_LT((b.calibration.p_hedge_in_base - a.calibration.p_hedge_in_base).norm(), 1e-6);
  EXPECT_TRUE(b.calibration.T_base_imu.matrix().isApprox(a.calibration.T_base_imu.matrix(), 1e-6));
  // Written again, the files are byte-identical.
  TempDir dir2;
  write_dataset(dir2.str(), b);
  for (const char* f : {"ips.csv", "ips_ranges.csv", "wheels.csv", "imu.csv", "calibration.yaml", "groundtruth.txt",
                        "groundtruth_twist.csv"}) {
    EXPECT_EQ(test::read_file(dir.file(f)), test::read_file(dir2.file(f))) << f;
  }
}

// ips_heading.csv is optional: written and read when the dataset has headings, removed when a
// dataset without them is written over one that had them. The calibration's axis comes along.
TEST(Dataset, PairedHeadingFileIsOptional) {
  TempDir dir;
  Dataset a = small_dataset();
  a.calibration.paired_axis_yaw_in_base_rad = 1.570796;
  for (int i = 0; i < 5; ++i) a.ips_heading.push_back({0.1 * i + 0.08, 0.25 * i - 0.5, 0.08, 5});
  write_dataset(dir.str(), a);
  Dataset b = read_dataset(dir.str());
  ASSERT_EQ(b.ips_heading.size(), 5u);
  EXPECT_DOUBLE_EQ(b.ips_heading[4].yaw_rad, 0.5);
  EXPECT_DOUBLE_EQ(b.ips_heading[2].time_since_emission_s, 0.08);
  EXPECT_EQ(b.ips_heading[1].address, 5);
  EXPECT_DOUBLE_EQ(b.calibration.paired_axis_yaw_in_base_rad, 1.570796);
  write_dataset(dir.str(), small_dataset());
  b = read_dataset(dir.str());
  EXPECT_TRUE(b.ips_heading.empty());
  EXPECT_EQ(b.calibration.paired_axis_yaw_in_base_rad, 0.0);
  write_file(dir.str() + "/ips_heading.csv", "t_s,yaw_rad,time_since_emission_s,address\n1.0,0.1,0.05,5\n0.5,0.1,0.05,5\n");
  EXPECT_NE(error_of<Error>([&] { read_dataset(dir.str()); }).find("ips_heading.csv:3"), std::string::npos)
      << error_of<Error>([&] { read_dataset(dir.str()); });
}

TEST(Dataset, MissingFileIsNamed) {
  TempDir dir;
  write_dataset(dir.str(), small_dataset());
  std::filesystem::remove(dir.file("wheels.csv"));
  const std::string msg = error_of<Error>([&] { read_dataset(dir.str()); });
  EXPECT_NE(msg.find("wheels.csv: file not found"), std::string::npos) << msg;
  EXPECT_NE(error_of<Error>([&] { read_dataset(dir.file("nope")); }).find("dataset directory not found"),
            std::string::npos);
}

TEST(Dataset, BackwardsTimestampsAreErrors) {
  TempDir dir;
  write_file(dir.file("wheels.csv"), "t_s,left_ticks,right_ticks\n0.0,0,0\n0.02,1,1\n0.01,2,2\n");
  std::string msg = error_of<ParseError>([&] { read_wheels(dir.file("wheels.csv")); });
  EXPECT_NE(msg.find("wheels.csv:4: field 't_s'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("before the previous"), std::string::npos) << msg;
  write_file(dir.file("imu.csv"), "t_s,sensor,x,y,z\n0.0,gyro,0,0,0\n0.001,accel,0,0,0\n0.0,gyro,0,0,0\n");
  msg = error_of<ParseError>([&] { read_imu(dir.file("imu.csv")); });
  EXPECT_NE(msg.find("imu.csv:4: field 't_s'"), std::string::npos) << msg;
  write_file(dir.file("ips.csv"), "t_s,x_m,y_m,z_m,flags,address,time_since_emission_s\n1,0,0,0,2,5,0.1\n0.5,0,0,0,2,5,0.1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_ips(dir.file("ips.csv")); }).find("ips.csv:3"), std::string::npos);
}

TEST(Dataset, DuplicateWheelStampIsError) {
  TempDir dir;
  write_file(dir.file("wheels.csv"), "t_s,left_ticks,right_ticks\n0.0,0,0\n0.0,1,1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_wheels(dir.file("wheels.csv")); }).find("equal to the previous"),
            std::string::npos);
}

TEST(Dataset, BadFieldValuesAreErrors) {
  TempDir dir;
  write_file(dir.file("imu.csv"), "t_s,sensor,x,y,z\n0.0,magnetometer,0,0,0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_imu(dir.file("imu.csv")); }).find("field 'sensor': 'magnetometer'"),
            std::string::npos);
  write_file(dir.file("ips.csv"), "t_s,x_m,y_m,z_m,flags,address,time_since_emission_s\n1,0,0,0,300,5,0.1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_ips(dir.file("ips.csv")); }).find("field 'flags'"), std::string::npos);
  write_file(dir.file("r.csv"), "t_s,time_since_emission_s,beacon_address,distance_m,valid\n1,0.1,1,-2,1\n");
  EXPECT_NE(error_of<ParseError>([&] { read_ips_ranges(dir.file("r.csv")); }).find("field 'distance_m'"),
            std::string::npos);
  write_file(dir.file("w.csv"), "t_s,left_ticks,right_ticks\n0.0,1.5,0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_wheels(dir.file("w.csv")); }).find("'1.5' is not an integer"),
            std::string::npos);
}

TEST(Dataset, WheelSpeedsTakeAnOptionalLateralVariance) {
  TempDir dir;
  write_file(dir.file("s.csv"), "t_s,left_mps,right_mps,left_var_m2ps2,right_var_m2ps2\n0.1,0.2,0.3,1e-4,2e-4\n");
  const auto plain = read_wheel_speeds(dir.file("s.csv"));
  ASSERT_EQ(plain.size(), 1u);
  EXPECT_EQ(plain[0].lateral_var, 0.0) << "not given";
  EXPECT_EQ(format_wheel_speeds(plain).find("lateral"), std::string::npos) << "nothing to write: the short layout";
  write_file(dir.file("l.csv"),
             "t_s,left_mps,right_mps,left_var_m2ps2,right_var_m2ps2,lateral_var_m2ps2\n0.1,0.2,0.3,1e-4,2e-4,3e-4\n");
  const auto lateral = read_wheel_speeds(dir.file("l.csv"));
  ASSERT_EQ(lateral.size(), 1u);
  EXPECT_DOUBLE_EQ(lateral[0].lateral_var, 3e-4);
  write_file(dir.file("back.csv"), format_wheel_speeds(lateral));
  EXPECT_DOUBLE_EQ(read_wheel_speeds(dir.file("back.csv"))[0].lateral_var, 3e-4);
  write_file(dir.file("bad.csv"),
             "t_s,left_mps,right_mps,left_var_m2ps2,right_var_m2ps2,lateral_var_m2ps2\n0.1,0.2,0.3,1e-4,2e-4,0\n");
  EXPECT_NE(error_of<ParseError>([&] { read_wheel_speeds(dir.file("bad.csv")); }).find("bad.csv:2: field 'lateral_var_m2ps2'"),
            std::string::npos);
}

TEST(Calibration, UnknownKeyAndBadValuesNamed) {
  TempDir dir;
  write_file(dir.file("c.yaml"), "wheels:\n  radius_m: 0.03\n  wheel_base: 0.2\n");
  EXPECT_NE(error_of<ConfigError>([&] { read_calibration(dir.file("c.yaml")); }).find("'wheels.wheel_base': unknown key"),
            std::string::npos);
  write_file(dir.file("c2.yaml"), "wheels:\n  radius_m: -0.03\n");
  EXPECT_NE(error_of<ConfigError>([&] { read_calibration(dir.file("c2.yaml")); }).find("'wheels.radius_m': must be > 0"),
            std::string::npos);
  write_file(dir.file("c3.yaml"), "ips:\n  beacons:\n    - {address: 1, p_in_map: [0, 0, 2]}\n    - {address: 1, p_in_map: [1, 0, 2]}\n");
  EXPECT_NE(error_of<ConfigError>([&] { read_calibration(dir.file("c3.yaml")); }).find("duplicate beacon address"),
            std::string::npos);
}

TEST(Calibration, TheRangeScaleRoundTripsAndIsChecked) {
  TempDir dir;
  Calibration c;
  EXPECT_EQ(format_calibration(c).find("range_scale"), std::string::npos) << "1 is the default: not written";
  c.ips_range_scale = 1.0034;
  write_calibration(dir.file("c.yaml"), c);
  EXPECT_DOUBLE_EQ(read_calibration(dir.file("c.yaml")).ips_range_scale, 1.0034);
  write_file(dir.file("bad.yaml"), "ips:\n  range_scale: 1.5\n");
  EXPECT_NE(error_of<ConfigError>([&] { read_calibration(dir.file("bad.yaml")); }).find("'ips.range_scale': must be in (0.8, 1.2)"),
            std::string::npos);
}

TEST(Calibration, OpticalRotationMatchesSensorsDoc) {
  // SENSORS.md: x_b = z_o, y_b = -x_o, z_b = -y_o. Gravity reaction (+z_b) reads -y in the optical frame.
  const Eigen::Matrix3d R = R_body_optical();
  EXPECT_TRUE((R * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE((R * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));
  EXPECT_TRUE((R.transpose() * Eigen::Vector3d(0, 0, 9.8)).isApprox(Eigen::Vector3d(0, -9.8, 0)));
  EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
}

}  // namespace fusionmap
