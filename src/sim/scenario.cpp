#include "sim/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "core/angles.hpp"
#include "core/rng.hpp"
#include "core/yaml_reader.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

Calibration default_robot() {
  Calibration c;
  c.hedge_address = 5;
  c.p_hedge_in_base = {-0.05, 0.0, 0.32};
  // D435i colour optical frame at the front of the robot, 20 cm up, looking forward.
  c.T_base_camera.linear() = R_body_optical();
  c.T_base_camera.translation() = Eigen::Vector3d(0.12, 0.0, 0.20);
  // The BMI055 sits a few mm from the colour sensor; same (optical) axes.
  c.T_base_imu.linear() = R_body_optical();
  c.T_base_imu.translation() = Eigen::Vector3d(0.1117, 0.0055, 0.1949);
  return c;
}

namespace {

PathSegment read_segment(YamlReader r) {
  PathSegment s;
  int kinds = 0;
  double v = 0.0;
  if (r.has("straight_m")) {
    r.read("straight_m", s.length_m);
    s.type = PathSegment::Type::kStraight;
    ++kinds;
  }
  if (r.has("turn_deg")) {
    r.read("turn_deg", v);
    s.type = PathSegment::Type::kTurn;
    s.angle_rad = v * kPi / 180.0;
    ++kinds;
  }
  if (r.has("arc_deg")) {
    r.read("arc_deg", v);
    s.type = PathSegment::Type::kArc;
    s.angle_rad = v * kPi / 180.0;
    ++kinds;
  }
  if (r.has("wait_s")) {
    r.read("wait_s", s.duration_s);
    s.type = PathSegment::Type::kWait;
    ++kinds;
  }
  r.read("radius_m", s.radius_m);
  if (kinds != 1) throw r.error("", "a path segment needs exactly one of straight_m, turn_deg, arc_deg, wait_s");
  if (s.type != PathSegment::Type::kArc && r.has("radius_m")) throw r.error("radius_m", "only arc_deg segments take a radius");
  if (s.radius_m < 0) throw r.error("radius_m", "must be >= 0");
  if (s.duration_s < 0) throw r.error("wait_s", "must be >= 0");
  r.finish();
  return s;
}

void read_ips(YamlReader r, IpsSimOptions& o) {
  r.read("rate_hz", o.rate_hz);
  r.read("period_jitter_s", o.period_jitter_s);
  r.read("latency_mean_s", o.latency_mean_s);
  r.read("latency_std_s", o.latency_std_s);
  r.read("latency_min_s", o.latency_min_s);
  r.read("latency_max_s", o.latency_max_s);
  r.read("host_delay_mean_s", o.host_delay_mean_s);
  r.read("host_delay_std_s", o.host_delay_std_s);
  r.read("host_delay_min_s", o.host_delay_min_s);
  r.read("host_delay_max_s", o.host_delay_max_s);
  r.read("range_noise_m", o.range_noise_m);
  r.read("temperature_offset_c", o.temperature_offset_c);
  r.read("beacon_scale_error_min", o.beacon_scale_error_min);
  r.read("beacon_scale_error_max", o.beacon_scale_error_max);
  r.read("beacon_survey_std_m", o.beacon_survey_std_m);
  r.read("temperature_coeff_per_c", o.temperature_coeff_per_c);
  r.read("temperature_rate_c_per_s", o.temperature_rate_c_per_s);
  r.read("beacon_miss_prob", o.beacon_miss_prob);
  r.read("dropout_prob", o.dropout_prob);
  r.read("dropout_mean_length", o.dropout_mean_length);
  r.read("outlier_prob", o.outlier_prob);
  r.read("outlier_min_m", o.outlier_min_m);
  r.read("outlier_max_m", o.outlier_max_m);
  r.read("paired_heading", o.paired_heading);
  r.read("round_robin", o.round_robin);
  r.read("range_bias_m", o.range_bias_m);
  r.read("nlos_prob", o.nlos_prob);
  r.read("nlos_excess_mean_m", o.nlos_excess_mean_m);
  r.read("paired_baseline_m", o.paired_baseline_m);
  r.read("paired_position_noise_m", o.paired_position_noise_m);
  std::vector<double> outages;
  r.read("outages", outages);
  if (outages.size() % 2 != 0) throw r.error("outages", "must list [start, end] pairs: an even count of numbers");
  o.outages.clear();
  for (std::size_t i = 0; i < outages.size(); i += 2) o.outages.emplace_back(outages[i], outages[i + 1]);
  r.finish();
}

void read_wheels(YamlReader r, WheelSimOptions& o) {
  r.read("rate_hz", o.rate_hz);
  r.read("time_jitter_s", o.time_jitter_s);
  r.read("left_radius_scale", o.left_radius_scale);
  r.read("right_radius_scale", o.right_radius_scale);
  r.read("wheelbase_scale", o.wheelbase_scale);
  r.read("slip_per_radps", o.slip_per_radps);
  r.read("slip_per_mps2", o.slip_per_mps2);
  r.read("slip_noise", o.slip_noise);
  r.read("stamp_delay_min_s", o.stamp_delay_min_s);
  r.read("stamp_delay_max_s", o.stamp_delay_max_s);
  r.read("counter_bits", o.counter_bits);
  r.finish();
}

void read_imu(YamlReader r, ImuSimOptions& o) {
  r.read("gyro_rate_hz", o.gyro_rate_hz);
  r.read("accel_rate_hz", o.accel_rate_hz);
  r.read("accel_time_offset_s", o.accel_time_offset_s);
  r.read("gyro_noise_density", o.gyro_noise_density);
  r.read("gyro_bias_rw", o.gyro_bias_rw);
  r.read("gyro_bias", o.gyro_bias);
  r.read("accel_noise_density", o.accel_noise_density);
  r.read("accel_bias_rw", o.accel_bias_rw);
  r.read("accel_bias", o.accel_bias);
  r.read("gyro_scale_error_std", o.gyro_scale_error_std);
  r.read("gyro_misalignment_std_deg", o.gyro_misalignment_std_deg);
  r.read("accel_scale_error_std", o.accel_scale_error_std);
  r.read("accel_misalignment_std_deg", o.accel_misalignment_std_deg);
  r.read("stamp_delay_min_s", o.stamp_delay_min_s);
  r.read("stamp_delay_max_s", o.stamp_delay_max_s);
  r.finish();
}

void read_camera(YamlReader r, CameraSimOptions& o) {
  r.read("enabled", o.enabled);
  r.read("rate_hz", o.rate_hz);
  r.read("exposure_s", o.exposure_s);
  r.read("depth_min_m", o.depth_min_m);
  r.read("depth_max_m", o.depth_max_m);
  r.read("depth_subpixel", o.depth_subpixel);
  r.read("depth_focal_px", o.depth_focal_px);
  r.read("stereo_baseline_m", o.stereo_baseline_m);
  r.read("edge_jump_ratio", o.edge_jump_ratio);
  r.read("edge_invalid_prob", o.edge_invalid_prob);
  r.read("depth_dropout_prob", o.depth_dropout_prob);
  r.read("rgb_noise_sigma", o.rgb_noise_sigma);
  r.read("ambient", o.ambient);
  r.read("diffuse", o.diffuse);
  r.read("rgb_format", o.rgb_format);
  r.read("jpeg_quality", o.jpeg_quality);
  r.read("calib_focal_error", o.calib_focal_error);
  r.read("calib_principal_error", o.calib_principal_error);
  r.read("calib_rotation_error_deg", o.calib_rotation_error_deg);
  r.read("calib_translation_error_m", o.calib_translation_error_m);
  r.read("gain_step_std", o.gain_step_std);
  r.read("gain_period_s", o.gain_period_s);
  r.read("flicker_amplitude", o.flicker_amplitude);
  r.read("flicker_hz", o.flicker_hz);
  r.read("depth_correlated_ratio", o.depth_correlated_ratio);
  r.read("depth_correlated_cell_px", o.depth_correlated_cell_px);
  r.finish();
}

void read_robot(YamlReader r, Calibration& c) {
  r.read("hedge_address", c.hedge_address);
  r.read("p_hedge_in_base", c.p_hedge_in_base);
  r.read("paired_axis_yaw_in_base_rad", c.paired_axis_yaw_in_base_rad);
  r.read("wheel_radius_m", c.wheel_radius_m);
  r.read("wheelbase_m", c.wheelbase_m);
  r.read("ticks_per_rev", c.ticks_per_rev);
  r.finish();
}

Texture read_texture(YamlReader r, Texture t) {
  r.read("kind", t.kind);
  r.read("seed", t.seed);
  r.read("scale_m", t.scale_m);
  r.read("rgb", t.rgb);
  if (t.kind != "noise" && t.kind != "checker" && t.kind != "stripes" && t.kind != "plain") {
    throw r.error("kind", "must be noise, checker, stripes or plain");
  }
  if (!(t.scale_m > 0)) throw r.error("scale_m", "must be > 0");
  r.finish();
  return t;
}

void read_world(YamlReader r, WorldOptions& w) {
  r.read("room_size_m", w.room_size_m);
  std::vector<YamlReader> walls = r.sequence("wall_textures");
  if (!walls.empty()) {
    if (walls.size() != 4) throw r.error("wall_textures", "needs 4 entries (walls x=0, y=0, x=max, y=max)");
    for (std::size_t i = 0; i < 4; ++i) w.wall_textures[i] = read_texture(walls[i], w.wall_textures[i]);
  }
  if (r.has("floor_texture")) w.floor_texture = read_texture(r.child("floor_texture"), w.floor_texture);
  if (r.has("ceiling_texture")) w.ceiling_texture = read_texture(r.child("ceiling_texture"), w.ceiling_texture);
  if (r.has("furniture")) {
    w.furniture.clear();
    for (YamlReader f : r.sequence("furniture")) {
      Furniture item;
      f.require("name", item.name);
      f.require("center_xy_m", item.center_xy_m);
      double yaw_deg = 0.0;
      f.read("yaw_deg", yaw_deg);
      item.yaw_rad = yaw_deg * kPi / 180.0;
      f.require("size_m", item.size_m);
      if (!(item.size_m.minCoeff() > 0)) throw f.error("size_m", "must be > 0 on every axis");
      if (f.has("texture")) item.texture = read_texture(f.child("texture"), item.texture);
      f.finish();
      w.furniture.push_back(item);
    }
  }
  std::vector<YamlReader> beacons = r.sequence("beacons");
  if (!beacons.empty()) {
    w.beacons.clear();
    for (YamlReader b : beacons) {
      Beacon beacon;
      b.require("address", beacon.address);
      b.require("p_in_map", beacon.p_in_map);
      b.finish();
      w.beacons.push_back(beacon);
    }
  }
  r.finish();
}

}  // namespace

void Scenario::validate(const std::string& where) const {
  if (!(duration_s > 0 && duration_s <= 24 * 3600)) throw ConfigError(where, "duration_s", "must be in (0, 86400]");
  if (!(groundtruth_rate_hz > 0 && groundtruth_rate_hz <= 1000)) {
    throw ConfigError(where, "groundtruth_rate_hz", "must be in (0, 1000]");
  }
  if (!(limits.v_max_mps > 0)) throw ConfigError(where, "limits.v_max_mps", "must be > 0");
  if (!(limits.omega_max_radps > 0)) throw ConfigError(where, "limits.omega_max_radps", "must be > 0");
  if (!(limits.a_max_mps2 > 0)) throw ConfigError(where, "limits.a_max_mps2", "must be > 0");
  if (!(limits.alpha_max_radps2 > 0)) throw ConfigError(where, "limits.alpha_max_radps2", "must be > 0");
  if (world.beacons.size() < 3) throw ConfigError(where, "world.beacons", "the IPS needs at least 3 beacons");
  if (!(world.room_size_m.minCoeff() > 0)) throw ConfigError(where, "world.room_size_m", "must be > 0 on every axis");
  for (std::size_t i = 0; i < world.furniture.size(); ++i) {
    const Furniture& f = world.furniture[i];
    // Every corner of the footprint inside the room, and the piece below the ceiling.
    bool inside = f.size_m.z() <= world.room_size_m.z();
    for (const double sx : {-0.5, 0.5}) {
      for (const double sy : {-0.5, 0.5}) {
        const Eigen::Vector2d c = f.center_xy_m + rotate2(f.yaw_rad, Eigen::Vector2d(sx * f.size_m.x(), sy * f.size_m.y()));
        inside &= c.x() >= 0 && c.y() >= 0 && c.x() <= world.room_size_m.x() && c.y() <= world.room_size_m.y();
      }
    }
    if (!inside) throw ConfigError(where, fmt::format("world.furniture[{}]", i), "does not fit inside the room");
  }
  ips.validate(where);
  wheels.validate(where);
  imu.validate(where);
  camera.validate(where);
  robot.validate(where);
}

Scenario load_scenario(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  Scenario s;
  s.robot = default_robot();
  s.name = fs::path(path).stem().string();
  r.read("description", s.description);
  r.read("duration_s", s.duration_s);
  r.read("groundtruth_rate_hz", s.groundtruth_rate_hz);
  r.read("start_yaw_spread_deg", s.start_yaw_spread_deg);
  if (!(s.start_yaw_spread_deg >= 0 && s.start_yaw_spread_deg <= 180)) {
    throw r.error("start_yaw_spread_deg", "must be in [0, 180] degrees");
  }
  std::vector<double> start;
  r.read("start", start);
  if (!start.empty()) {
    if (start.size() != 3) throw r.error("start", "must be [x_m, y_m, yaw_deg]");
    s.start = {start[0], start[1], start[2] * kPi / 180.0};
  }
  {
    YamlReader l = r.child("limits");
    l.read("v_max_mps", s.limits.v_max_mps);
    l.read("omega_max_radps", s.limits.omega_max_radps);
    l.read("a_max_mps2", s.limits.a_max_mps2);
    l.read("alpha_max_radps2", s.limits.alpha_max_radps2);
    l.finish();
  }
  for (YamlReader seg : r.sequence("path")) s.path.push_back(read_segment(seg));
  read_world(r.child("world"), s.world);
  read_robot(r.child("robot"), s.robot);
  {
    YamlReader sensors = r.child("sensors");
    read_ips(sensors.child("ips"), s.ips);
    read_wheels(sensors.child("wheels"), s.wheels);
    read_imu(sensors.child("imu"), s.imu);
    read_camera(sensors.child("camera"), s.camera);
    sensors.finish();
  }
  r.finish();
  s.robot.beacons = s.world.beacons;
  s.validate(path);
  return s;
}

double start_yaw_offset(const Scenario& sc, uint64_t seed) {
  if (sc.start_yaw_spread_deg <= 0) return 0.0;
  Rng rng(seed, "start_yaw");
  const double spread = sc.start_yaw_spread_deg * kPi / 180.0;
  return rng.uniform(-spread, spread);
}

namespace {
/// The rest and the turn onto the path's heading that start a seed with a heading offset d.
std::vector<PathSegment> start_prefix(double d) {
  if (d == 0.0) return {};
  PathSegment rest, turn;
  rest.type = PathSegment::Type::kWait;
  rest.duration_s = 1.0;
  turn.type = PathSegment::Type::kTurn;
  turn.angle_rad = -d;
  return {rest, turn};
}
}  // namespace

GroundTruth scenario_ground_truth(const Scenario& sc, uint64_t seed) {
  const double d = start_yaw_offset(sc, seed);
  return GroundTruth(sc.start + Eigen::Vector3d(0.0, 0.0, d), sc.path, sc.limits, sc.duration_s, start_prefix(d));
}

double scenario_path_end(const Scenario& sc, uint64_t seed) {
  double t = 0.0;
  for (const PathSegment& s : start_prefix(start_yaw_offset(sc, seed))) t += segment_duration(s, sc.limits);
  for (const PathSegment& s : sc.path) t += segment_duration(s, sc.limits);
  return t;
}

std::string builtin_scenario_dir() {
  if (const char* env = std::getenv("FUSIONMAP_SCENARIO_DIR")) return env;
  return (fs::path(FUSIONMAP_SOURCE_DIR) / "scenarios").string();
}

std::string resolve_scenario(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || fs::exists(name_or_path)) return name_or_path;
  const fs::path p = fs::path(builtin_scenario_dir()) / (name_or_path + ".yaml");
  if (!fs::exists(p)) {
    throw Error(fmt::format("unknown scenario '{}': no {} (see `fusionmap simulate --list`)", name_or_path, p.string()));
  }
  return p.string();
}

std::vector<std::string> list_scenarios() {
  std::vector<std::string> names;
  const fs::path dir(builtin_scenario_dir());
  if (!fs::is_directory(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".yaml") names.push_back(e.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace fusionmap
