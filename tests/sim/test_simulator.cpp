#include <gtest/gtest.h>

#include <algorithm>

#include "core/error.hpp"
#include "core/angles.hpp"
#include "io/dataset.hpp"
#include "io/trajectory_io.hpp"
#include "sim/simulator.hpp"
#include "test_util.hpp"

namespace fusionmap {

using test::error_of;
using test::TempDir;
using test::write_file;

namespace {
const char* kFiles[] = {"groundtruth.txt", "groundtruth_twist.csv", "ips.csv",         "ips_ranges.csv",
                        "wheels.csv",      "imu.csv",               "calibration.yaml", "ips_truth.csv"};
}

TEST(Simulator, SameSeedGivesByteIdenticalFiles) {
  const std::string path = resolve_scenario("paper_v030_w078");
  const Scenario sc = load_scenario(path);
  TempDir a, b, c;
  write_simulation(a.str(), simulate(sc, 7), path, 7);
  write_simulation(b.str(), simulate(sc, 7), path, 7);
  write_simulation(c.str(), simulate(sc, 8), path, 8);
  for (const char* f : kFiles) {
    const std::string fa = test::read_file(a.file(f));
    ASSERT_FALSE(fa.empty()) << f;
    EXPECT_EQ(fa, test::read_file(b.file(f))) << f;
  }
  EXPECT_NE(test::read_file(a.file("ips.csv")), test::read_file(c.file("ips.csv")));
  EXPECT_NE(test::read_file(a.file("imu.csv")), test::read_file(c.file("imu.csv")));
  // The paper scenarios draw the start heading per seed (start_yaw_spread_deg), so their ground
  // truth differs between seeds; without the spread it does not.
  EXPECT_NE(test::read_file(a.file("groundtruth.txt")), test::read_file(c.file("groundtruth.txt")));
  Scenario fixed = sc;
  fixed.start_yaw_spread_deg = 0.0;
  EXPECT_EQ(format_tum(simulate(fixed, 7).dataset.groundtruth), format_tum(simulate(fixed, 8).dataset.groundtruth));
}

// The start heading: offset per seed within the spread, the robot turning back onto the path's
// heading after a 1 s rest, and the offset recorded in simulation.yaml.
TEST(Simulator, StartHeadingIsDrawnPerSeedAndTurnedBack) {
  const std::string path = resolve_scenario("paper_v030_w078");
  const Scenario sc = load_scenario(path);
  ASSERT_EQ(sc.start_yaw_spread_deg, 180.0);
  double lo = 1e9, hi = -1e9;
  for (uint64_t seed = 1; seed <= 40; ++seed) {
    const double d = start_yaw_offset(sc, seed);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
    const GroundTruth gt = scenario_ground_truth(sc, seed);
    EXPECT_NEAR(gt.at(0.0).yaw, sc.start.z() + d, 1e-12);
    EXPECT_NEAR(gt.at(0.9).yaw, sc.start.z() + d, 1e-12);  // Resting.
    // The turn's duration under the cosine ramps (sim/motion_profile.hpp): cruise at omega_max
    // when the turn is long enough, else a peak below it with no cruise.
    const double w = sc.limits.omega_max_radps, alpha = sc.limits.alpha_max_radps2;
    const double ramp = M_PI * w / (2 * alpha);
    const double turn = std::abs(d) >= w * ramp ? std::abs(d) / w + ramp : std::sqrt(2 * M_PI * std::abs(d) / alpha);
    // Halfway through the path's own 1 s rest after the turn, the heading is the path's again and
    // the robot has not moved; 1 s later it drives.
    const double t_rest = 1.0 + turn + 0.5;
    EXPECT_NEAR(wrap_angle(gt.at(t_rest).yaw - sc.start.z()), 0.0, 1e-9) << seed;
    EXPECT_NEAR(gt.at(t_rest).x, sc.start.x(), 1e-9) << seed;
    EXPECT_GT(gt.at(t_rest + 1.0).v, 0.01) << seed;
  }
  EXPECT_LT(lo, -2.0);  // Spread over most of [-pi, pi].
  EXPECT_GT(hi, 2.0);
  TempDir d;
  write_simulation(d.str(), simulate(sc, 5), path, 5);
  EXPECT_NE(test::read_file(d.file("simulation.yaml")).find("start_yaw_offset_deg:"), std::string::npos);
  EXPECT_NE(test::read_file(d.file("simulation.yaml")).find("true_beacons:"), std::string::npos);
}

TEST(Simulator, SensorStreamsAreIndependent) {
  // Changing the IPS settings must not change the IMU's or the wheels' noise.
  const std::string path = resolve_scenario("paper_v015_w039");
  Scenario sc = load_scenario(path);
  const SimulationResult r1 = simulate(sc, 3);
  sc.ips.outlier_prob = 0.3;
  sc.ips.range_noise_m = 0.05;
  const SimulationResult r2 = simulate(sc, 3);
  EXPECT_EQ(format_imu(r1.dataset.imu), format_imu(r2.dataset.imu));
  EXPECT_EQ(format_wheels(r1.dataset.wheels), format_wheels(r2.dataset.wheels));
  EXPECT_NE(format_ips(r1.dataset.ips), format_ips(r2.dataset.ips));
}

TEST(Simulator, WrittenDatasetReadsBack) {
  const std::string path = resolve_scenario("paper_v015_w078");
  const SimulationResult r = simulate(load_scenario(path), 2);
  TempDir d;
  write_simulation(d.str(), r, path, 2);
  const Dataset back = read_dataset(d.str());
  EXPECT_EQ(back.ips.size(), r.dataset.ips.size());
  EXPECT_EQ(back.imu.size(), r.dataset.imu.size());
  EXPECT_EQ(back.groundtruth.size(), 6001u);
  EXPECT_EQ(read_ips_truth(d.file("ips_truth.csv")).size(), r.ips_truth.size());
}

TEST(Scenarios, BuiltInsLoadAndCoverThePaper) {
  const auto names = list_scenarios();
  for (const char* required : {"stationary", "paper_v015_w039", "paper_v015_w078", "paper_v030_w039",
                               "paper_v030_w078", "scan", "coverage"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), required), names.end()) << required;
  }
  for (const auto& n : names) EXPECT_NO_THROW(load_scenario(resolve_scenario(n))) << n;
  EXPECT_GE(load_scenario(resolve_scenario("coverage")).duration_s, 600.0);
  EXPECT_EQ(load_scenario(resolve_scenario("stationary")).duration_s, 60.0);
  const Scenario scan = load_scenario(resolve_scenario("scan"));
  EXPECT_DOUBLE_EQ(scan.limits.omega_max_radps, 0.2);
}

TEST(Scenarios, BadFilesGiveNamedErrors) {
  TempDir d;
  write_file(d.file("a.yaml"), "duration_s: 10\nsensors:\n  ips:\n    rate_hz: 12\n    noise: 0.1\n");
  EXPECT_NE(error_of<ConfigError>([&] { load_scenario(d.file("a.yaml")); }).find("'sensors.ips.noise': unknown key"),
            std::string::npos);
  write_file(d.file("b.yaml"), "path:\n  - {straight_m: 1, turn_deg: 90}\n");
  EXPECT_NE(error_of<ConfigError>([&] { load_scenario(d.file("b.yaml")); }).find("exactly one of"), std::string::npos);
  write_file(d.file("c.yaml"), "sensors:\n  ips:\n    rate_hz: 100\n");
  EXPECT_NE(error_of<ConfigError>([&] { load_scenario(d.file("c.yaml")); }).find("'sensors.ips.rate_hz'"),
            std::string::npos);
  write_file(d.file("e.yaml"), "sensors:\n  ips:\n    outages: [1, 2, 3]\n");
  EXPECT_NE(error_of<ConfigError>([&] { load_scenario(d.file("e.yaml")); }).find("even count"), std::string::npos);
  EXPECT_NE(error_of<Error>([] { resolve_scenario("no_such_scenario"); }).find("unknown scenario 'no_such_scenario'"),
            std::string::npos);
}

}  // namespace fusionmap

namespace fusionmap {

// The built-in room is sane for the camera step: every scenario's robot (footprint radius 0.2 m)
// stays inside the walls and clear of the furniture.
TEST(Scenarios, RobotStaysInRoomAndClearOfFurniture) {
  for (const auto& name : list_scenarios()) {
    const Scenario sc = load_scenario(resolve_scenario(name));
    const GroundTruth gt(sc.start, sc.path, sc.limits, sc.duration_s);
    std::string problem;
    for (double t = 0; t <= sc.duration_s && problem.empty(); t += 0.1) {
      const KinematicState s = gt.at(t);
      if (s.x < 0.2 || s.y < 0.2 || s.x > sc.world.room_size_m.x() - 0.2 || s.y > sc.world.room_size_m.y() - 0.2) {
        problem = "leaves the room at t=" + std::to_string(t);
      }
      for (const Furniture& f : sc.world.furniture) {
        // Distance from the robot centre to the box footprint, in the box frame.
        const Eigen::Vector2d d = rotate2(-f.yaw_rad, Eigen::Vector2d(s.x, s.y) - f.center_xy_m);
        const Eigen::Vector2d out = (d.cwiseAbs() - 0.5 * f.size_m.head<2>()).cwiseMax(0.0);
        if (out.norm() <= 0.2) problem = "hits the " + f.name + " at t=" + std::to_string(t);
      }
    }
    EXPECT_TRUE(problem.empty()) << name << " " << problem;
  }
}

TEST(Scenarios, FurnitureOutsideRoomIsAnError) {
  test::TempDir d;
  test::write_file(d.file("f.yaml"), "world:\n  furniture:\n    - {name: bed, center_xy_m: [5.9, 1.0], size_m: [2, 1, 0.5]}\n");
  EXPECT_NE(test::error_of<ConfigError>([&] { load_scenario(d.file("f.yaml")); }).find("world.furniture[0]"),
            std::string::npos);
}

}  // namespace fusionmap
