#pragma once
// Scenario builders for the simulator tests.
#include "sim/scenario.hpp"
#include "sim/simulator.hpp"

namespace fusionmap::test {

/// A scenario with every random error source off, on the default robot and room.
inline Scenario quiet_scenario(double duration_s, std::vector<PathSegment> path) {
  Scenario s;
  s.name = "test";
  s.robot = default_robot();
  s.robot.beacons = s.world.beacons;
  s.duration_s = duration_s;
  s.path = std::move(path);
  s.ips.dropout_prob = 0;
  s.ips.outlier_prob = 0;
  s.ips.beacon_miss_prob = 0;
  s.ips.temperature_offset_c = 0;
  s.ips.beacon_survey_std_m = 0;
  s.wheels.slip_noise = 0;
  s.wheels.slip_per_mps2 = 0;
  s.wheels.slip_per_radps = 0;
  s.wheels.time_jitter_s = 0;
  s.wheels.stamp_delay_min_s = s.wheels.stamp_delay_max_s = 0;
  s.wheels.counter_bits = 0;
  s.imu.gyro_scale_error_std = s.imu.accel_scale_error_std = 0;
  s.imu.gyro_misalignment_std_deg = s.imu.accel_misalignment_std_deg = 0;
  s.imu.stamp_delay_min_s = s.imu.stamp_delay_max_s = 0;
  return s;
}

inline PathSegment straight(double m) {
  PathSegment p;
  p.type = PathSegment::Type::kStraight;
  p.length_m = m;
  return p;
}
inline PathSegment turn(double rad) {
  PathSegment p;
  p.type = PathSegment::Type::kTurn;
  p.angle_rad = rad;
  return p;
}
inline PathSegment arc(double rad, double radius = 0.0) {
  PathSegment p;
  p.type = PathSegment::Type::kArc;
  p.angle_rad = rad;
  p.radius_m = radius;
  return p;
}
inline PathSegment wait(double s) {
  PathSegment p;
  p.type = PathSegment::Type::kWait;
  p.duration_s = s;
  return p;
}

}  // namespace fusionmap::test
