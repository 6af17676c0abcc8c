#include "fusion/config.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "core/yaml_reader.hpp"
#include "fusion/config_checks.hpp"
#include "fusion/extrinsics.hpp"

namespace fusionmap::fusion {

namespace {

std::array<bool, kRlCount> mask_of(std::initializer_list<int> vars) {
  std::array<bool, kRlCount> m{};
  for (int v : vars) m[v] = true;
  return m;
}

void read_common(YamlReader& r, SensorCommon& s) {
  r.read("enabled", s.enabled);
  read_mask(r, "config", s.config, false);
  read_rejection_threshold(r, s.rejection_threshold);
  r.read("timeout_s", s.timeout_s);
  if (!(s.timeout_s > 0)) throw r.error("timeout_s", "must be > 0");
  r.read("max_consecutive_rejections", s.max_consecutive_rejections);
  if (s.max_consecutive_rejections < 0) throw r.error("max_consecutive_rejections", "must be >= 0");
  if (r.has("robust_loss")) {
    std::string loss;
    r.read("robust_loss", loss);
    if (loss == "none") s.robust_loss = RobustLoss::kNone;
    else if (loss == "huber") s.robust_loss = RobustLoss::kHuber;
    else if (loss == "cauchy") s.robust_loss = RobustLoss::kCauchy;
    else throw r.error("robust_loss", "must be none, huber or cauchy");
  }
  r.read("robust_scale", s.robust_scale);
  if (!(s.robust_scale > 0) || !std::isfinite(s.robust_scale)) throw r.error("robust_scale", "must be > 0 (sigmas)");
  s.T_base_sensor = read_T_base_sensor(r);
}

/// A sensor's mask, checked only when the sensor is in use (a disabled one may select nothing).
void check_sensor_mask(const std::string& file, const std::string& sensor, const SensorCommon& s,
                       std::initializer_list<int> allowed) {
  if (s.enabled) check_mask(file, sensor + ".config", s.config, allowed);
}

}  // namespace

FusionConfig default_fusion_config() {
  FusionConfig c;
  c.ips.config = mask_of({kRlX, kRlY});
  c.ips.rejection_threshold = 4.0;
  c.ips.timeout_s = 0.5;
  c.ips.max_consecutive_rejections = 12;
  c.ips_heading.config = mask_of({kRlYaw});
  c.ips_heading.rejection_threshold = 4.0;
  c.ips_heading.timeout_s = 0.5;
  c.ips_heading.max_consecutive_rejections = 12;
  c.wheels.config = mask_of({kRlVx, kRlVy});
  c.wheels.rejection_threshold = 6.0;
  c.wheels.timeout_s = 0.2;
  c.imu.config = mask_of({kRlVyaw, kRlAx, kRlAy});
  c.imu.rejection_threshold = 8.0;
  c.imu.timeout_s = 0.1;
  c.visual_odometry.enabled = false;
  c.visual_odometry.config = mask_of({kRlVx, kRlVy, kRlVyaw});
  c.visual_odometry.rejection_threshold = 6.0;
  c.visual_odometry.timeout_s = 2.0;
  return c;
}

void FusionConfig::finalize() {
  const int n = state_dim();
  if (!(frequency >= 0 && frequency <= 1000)) throw ConfigError(source, "frequency", "must be in [0, 1000] Hz");
  if (!(sensor_timeout > 0)) throw ConfigError(source, "sensor_timeout", "must be > 0");
  if (!(history_length >= 0 && history_length <= 60)) throw ConfigError(source, "history_length", "must be in [0, 60] s");
  if (!(max_time_jump > 0)) throw ConfigError(source, "max_time_jump", "must be > 0 s (.inf disables the check)");
  if (heading_hypotheses < 1 || heading_hypotheses > 12) {
    throw ConfigError(source, "heading_hypotheses", "must be in [1, 12]");
  }
  if (process_noise_covariance.empty()) {
    process_noise_covariance = two_d_mode
        ? std::vector<double>{1e-5, 1e-5, 1e-7, 0.05, 1e-4, 0.5, 1.0, 1.0, 1e-9, 1e-6}
        : std::vector<double>{0.05, 0.05, 0.06, 0.03, 0.03, 0.06, 0.025, 0.025, 0.04, 0.01, 0.01, 0.02, 0.01, 0.01, 0.015};
  }
  if (initial_estimate_covariance.empty()) {
    initial_estimate_covariance = two_d_mode
        ? std::vector<double>{1.0, 1.0, 0.5, 0.01, 0.01, 0.01, 0.1, 0.1, 1e-5, 1e-3}
        : std::vector<double>(15, 1e-3);
  }
  if (initial_state.empty()) initial_state.assign(n, 0.0);
  check_diagonal(source, "process_noise_covariance", process_noise_covariance, n, true);
  check_diagonal(source, "initial_estimate_covariance", initial_estimate_covariance, n, false);
  check_finite(source, "initial_state", initial_state);
  if (static_cast<int>(initial_state.size()) != n) {
    throw ConfigError(source, "initial_state", fmt::format("needs {} values, got {}", n, initial_state.size()));
  }
  if (ips.mode != "position" && ips.mode != "ranges") throw ConfigError(source, "ips.mode", "must be 'position' or 'ranges'");
  if (!(ips.noise_m > 0)) throw ConfigError(source, "ips.noise_m", "must be > 0");
  if (!(ips.range_noise_m > 0)) throw ConfigError(source, "ips.range_noise_m", "must be > 0");
  if (!(ips.delay_s >= 0)) throw ConfigError(source, "ips.delay_s", "must be >= 0");
  if (!(ips.host_delay_s >= 0 && ips.host_delay_s < 1)) throw ConfigError(source, "ips.host_delay_s", "must be in [0, 1) s");
  if (!(ips.start_window_s > 0 && ips.start_window_s <= 5)) throw ConfigError(source, "ips.start_window_s", "must be in (0, 5] s");
  health.check(source);
  ips.mixture.check(source);
  ips.online_scale.check(source);
  if (ips.online_scale.enabled && ips.mode != "ranges") {
    throw ConfigError(source, "ips.online_scale.enabled", "the online range scale needs ips.mode: ranges");
  }
  if (ips.mixture.enabled && ips.mode != "ranges") {
    throw ConfigError(source, "ips.mixture.enabled", "the range error mixture needs ips.mode: ranges");
  }
  if (!(ips_heading.noise_rad > 0) || !std::isfinite(ips_heading.noise_rad)) {
    throw ConfigError(source, "ips_heading.noise_rad", "must be > 0");
  }
  if (wheels.input != "ticks" && wheels.input != "speeds" && wheels.input != "twist") {
    throw ConfigError(source, "wheels.input", "must be 'ticks', 'speeds' or 'twist'");
  }
  if (wheels.speeds_stamp != "instant" && wheels.speeds_stamp != "end_of_interval") {
    throw ConfigError(source, "wheels.speeds_stamp", "must be 'instant' or 'end_of_interval'");
  }
  if (!(wheels.vx_noise_mps > 0)) throw ConfigError(source, "wheels.vx_noise_mps", "must be > 0");
  if (!(wheels.vy_noise_mps > 0)) throw ConfigError(source, "wheels.vy_noise_mps", "must be > 0");
  if (!(wheels.vyaw_noise_radps > 0)) throw ConfigError(source, "wheels.vyaw_noise_radps", "must be > 0");
  if (!(imu.gyro_noise_radps > 0)) throw ConfigError(source, "imu.gyro_noise_radps", "must be > 0");
  if (!(imu.accel_noise_mps2 > 0)) throw ConfigError(source, "imu.accel_noise_mps2", "must be > 0");
  if (!(imu.calibrate_at_rest_s >= 0)) throw ConfigError(source, "imu.calibrate_at_rest_s", "must be >= 0");
  if (!(imu.angular_acceleration_window_s >= 0) || !std::isfinite(imu.angular_acceleration_window_s)) {
    throw ConfigError(source, "imu.angular_acceleration_window_s", "must be finite and >= 0");
  }
  check_sensor_mask(source, "ips", ips, {kRlX, kRlY});
  check_sensor_mask(source, "ips_heading", ips_heading, {kRlYaw});
  check_sensor_mask(source, "wheels", wheels, {kRlVx, kRlVy, kRlVyaw});
  check_sensor_mask(source, "imu", imu, {kRlVyaw, kRlAx, kRlAy});
  if (visual_odometry.differential) {
    check_sensor_mask(source, "visual_odometry", visual_odometry, {kRlVx, kRlVy, kRlVyaw});
  } else {
    check_sensor_mask(source, "visual_odometry", visual_odometry, {kRlX, kRlY, kRlYaw});
  }
  for (double v : {visual_odometry.position_noise_m, visual_odometry.yaw_noise_rad, visual_odometry.linear_noise_mps,
                    visual_odometry.angular_noise_radps}) {
    if (!(v > 0)) throw ConfigError(source, "visual_odometry", "every noise value must be > 0");
  }
  if (wheels.T_base_sensor) {
    throw ConfigError(source, "wheels.T_base_sensor", "the wheels measure base_link's own motion: no mounting transform");
  }
  if (visual_odometry.T_base_sensor) {
    throw ConfigError(source, "visual_odometry.T_base_sensor", "the poses are base_link's already: no mounting transform");
  }
  if (ips.config[kRlX] != ips.config[kRlY]) throw ConfigError(source, "ips.config", "x and y are fused together or not at all");
  if (imu.config[kRlAx] != imu.config[kRlAy]) throw ConfigError(source, "imu.config", "ax and ay are fused together or not at all");
  if (!two_d_mode) {
    throw ConfigError(source, "two_d_mode",
                      "the IPS/wheel/IMU dataset pipeline is planar; 3D mode runs on ROS bag input (fusionmap fuse-bag)");
  }
}

FusionConfig load_fusion_config(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  FusionConfig c = default_fusion_config();
  c.source = path;
  r.read("frequency", c.frequency);
  r.read("sensor_timeout", c.sensor_timeout);
  r.read("two_d_mode", c.two_d_mode);
  r.read("estimate_gyro_bias", c.estimate_gyro_bias);
  r.read("estimate_wheel_slip", c.estimate_wheel_slip);
  r.read("history_length", c.history_length);
  r.read("max_time_jump", c.max_time_jump);
  r.read("initialize_from_ips", c.initialize_from_ips);
  r.read("heading_hypotheses", c.heading_hypotheses);
  r.read("initial_state", c.initial_state);
  r.read("process_noise_covariance", c.process_noise_covariance);
  r.read("initial_estimate_covariance", c.initial_estimate_covariance);
  r.read("map_frame", c.map_frame);
  r.read("odom_frame", c.odom_frame);
  r.read("base_link_frame", c.base_link_frame);
  r.read("world_frame", c.world_frame);
  {
    YamlReader s = r.child("ips");
    read_common(s, c.ips);
    s.read("mode", c.ips.mode);
    s.read("noise_m", c.ips.noise_m);
    s.read("range_noise_m", c.ips.range_noise_m);
    s.read("delay_from_data", c.ips.delay_from_data);
    s.read("delay_s", c.ips.delay_s);
    s.read("host_delay_s", c.ips.host_delay_s);
    s.read("start_window_s", c.ips.start_window_s);
    if (s.has("mixture")) {
      YamlReader mx = s.child("mixture");
      RangeMixtureConfig& m = c.ips.mixture;
      mx.read("enabled", m.enabled);
      mx.read("window", m.window);
      mx.read("refit_every", m.refit_every);
      mx.read("min_samples", m.min_samples);
      mx.read("nlos_mean_m", m.nlos_mean_m);
      mx.read("nlos_std_m", m.nlos_std_m);
      mx.read("nlos_weight", m.nlos_weight);
      mx.finish();
    }
    if (s.has("online_scale")) {
      YamlReader sc = s.child("online_scale");
      RangeScaleConfig& o = c.ips.online_scale;
      sc.read("enabled", o.enabled);
      sc.read("window", o.window);
      sc.read("refit_every", o.refit_every);
      sc.read("min_samples", o.min_samples);
      sc.read("prior_std", o.prior_std);
      sc.read("cut_sigmas", o.cut_sigmas);
      sc.finish();
    }
    s.finish();
  }
  if (r.has("ips_heading")) {
    YamlReader s = r.child("ips_heading");
    read_common(s, c.ips_heading);
    s.read("noise_rad", c.ips_heading.noise_rad);
    s.finish();
  }
  {
    YamlReader s = r.child("wheels");
    read_common(s, c.wheels);
    s.read("input", c.wheels.input);
    s.read("vx_noise_mps", c.wheels.vx_noise_mps);
    s.read("vy_noise_mps", c.wheels.vy_noise_mps);
    s.read("vyaw_noise_radps", c.wheels.vyaw_noise_radps);
    s.read("dejitter_stamps", c.wheels.dejitter_stamps);
    s.read("speeds_stamp", c.wheels.speeds_stamp);
    s.read("derive_yaw_rate_noise", c.wheels.derive_yaw_rate_noise);
    s.finish();
  }
  {
    YamlReader s = r.child("imu");
    read_common(s, c.imu);
    s.read("gyro_noise_radps", c.imu.gyro_noise_radps);
    s.read("accel_noise_mps2", c.imu.accel_noise_mps2);
    s.read("remove_gravitational_acceleration", c.imu.remove_gravitational_acceleration);
    s.read("calibrate_at_rest_s", c.imu.calibrate_at_rest_s);
    s.read("angular_acceleration_window_s", c.imu.angular_acceleration_window_s);
    s.finish();
  }
  {
    YamlReader s = r.child("visual_odometry");
    read_common(s, c.visual_odometry);
    s.read("file", c.visual_odometry.file);
    s.read("differential", c.visual_odometry.differential);
    s.read("position_noise_m", c.visual_odometry.position_noise_m);
    s.read("yaw_noise_rad", c.visual_odometry.yaw_noise_rad);
    s.read("linear_noise_mps", c.visual_odometry.linear_noise_mps);
    s.read("angular_noise_radps", c.visual_odometry.angular_noise_radps);
    s.finish();
  }
  if (r.has("health")) {
    YamlReader s = r.child("health");
    s.read("enabled", c.health.enabled);
    s.read("window", c.health.window);
    s.read("max_gated_fraction", c.health.max_gated_fraction);
    s.read("max_mean_nis", c.health.max_mean_nis);
    s.read("max_position_std_m", c.health.max_position_std_m);
    s.read("max_speed_mps", c.health.max_speed_mps);
    s.read("max_yaw_rate_radps", c.health.max_yaw_rate_radps);
    s.read("reset", c.health.reset);
    s.read("max_resets", c.health.max_resets);
    s.finish();
  }
  r.finish();
  c.finalize();
  return c;
}

std::string builtin_config_path(const std::string& name) {
  if (const char* env = std::getenv("FUSIONMAP_CONFIG_DIR")) return (std::filesystem::path(env) / name).string();
  return (std::filesystem::path(FUSIONMAP_SOURCE_DIR) / "config" / name).string();
}

}  // namespace fusionmap::fusion
