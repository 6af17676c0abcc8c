#include "fusion/sensor_set.hpp"

#include <fmt/format.h>

#include <array>

namespace fusionmap::fusion {

SensorSet sensor_set(const FusionConfig& cfg, const Dataset& d) {
  SensorSet s;
  const bool ips_on = cfg.ips.enabled && cfg.ips.config[kRlX];
  s.ips_fixes = ips_on && cfg.ips.mode == "position" && !d.ips.empty();
  s.ips_ranges = ips_on && cfg.ips.mode == "ranges" && !d.ips_ranges.empty();
  s.ips_heading = cfg.ips_heading.enabled && !d.ips_heading.empty();
  const bool wheel_data = cfg.wheels.input == "speeds" ? !d.wheel_speeds.empty()
                          : cfg.wheels.input == "twist" ? !d.body_twist.empty()
                                                        : d.wheels.size() >= 2;
  s.wheels = cfg.wheels.enabled && wheel_data;
  bool any_gyro = false, any_accel = false;
  for (const ImuSample& m : d.imu) (m.kind == ImuKind::kGyro ? any_gyro : any_accel) = true;
  s.gyro = cfg.imu.enabled && cfg.imu.config[kRlVyaw] && any_gyro;
  s.accel = cfg.imu.enabled && cfg.imu.config[kRlAx] && any_accel;
  s.vo = cfg.visual_odometry.enabled && !d.visual_odometry.empty();

  if (s.ips_fixes) s.used.push_back("IPS fixes");
  if (s.ips_ranges) s.used.push_back("IPS raw ranges");
  if (s.ips_heading) s.used.push_back("paired-beacon heading");
  if (s.wheels) s.used.push_back(fmt::format("wheels ({})", cfg.wheels.input));
  if (s.gyro) s.used.push_back("IMU gyro");
  if (s.accel) s.used.push_back("IMU accelerometer");
  if (s.vo) s.used.push_back(cfg.visual_odometry.differential ? "visual odometry (differential)" : "visual odometry (absolute)");

  // Which planar variables each fused sensor measures.
  std::array<bool, PlanarState::kDim> m{};
  if (s.absolute_position()) m[PlanarState::kX] = m[PlanarState::kY] = true;
  if (s.ips_heading) m[PlanarState::kYaw] = true;
  auto mark = [&m](const std::array<bool, kRlCount>& mask) {
    for (int i = 0; i < kRlCount; ++i) {
      const int k = PlanarState::from_rl(i);
      if (mask[i] && k >= 0) m[k] = true;
    }
  };
  if (s.wheels) mark(cfg.wheels.config);
  if (s.gyro) m[PlanarState::kVyaw] = m[PlanarState::kGyroBias] = true;
  if (s.accel) m[PlanarState::kAx] = m[PlanarState::kAy] = true;
  if (s.vo) mark(cfg.visual_odometry.config);
  if (s.wheels) m[PlanarState::kWheelSlip] = true;
  static const char* kNames[PlanarState::kDim] = {"x", "y", "yaw", "vx", "vy", "vyaw", "ax", "ay", "gyro_bias", "wheel_slip"};
  for (int k = 0; k < PlanarState::kDim; ++k) {
    if (k == PlanarState::kGyroBias && !cfg.estimate_gyro_bias) continue;
    if (k == PlanarState::kWheelSlip && !cfg.estimate_wheel_slip) continue;
    (m[k] ? s.measured : s.predicted_only).push_back(kNames[k]);
  }
  return s;
}

std::vector<std::string> describe(const SensorSet& s) {
  std::vector<std::string> out;
  out.push_back(fmt::format("sensors fused: {}", s.used.empty() ? "none" : fmt::to_string(fmt::join(s.used, ", "))));
  if (!s.predicted_only.empty()) {
    out.push_back(fmt::format("measured directly by no fused sensor (only predicted, or seen through the others over time): {}",
                              fmt::join(s.predicted_only, ", ")));
  }
  if (!s.absolute_position()) {
    out.push_back("no IPS: x, y and yaw are dead reckoning from the start pose (initial_state), in the odom frame; "
                  "they drift without bound");
  } else if (!s.ips_heading && !s.gyro && !s.wheels && !s.vo) {
    out.push_back("yaw is observed only through the IPS lever arm and the track of the fixes");
  }
  return out;
}

}  // namespace fusionmap::fusion
