#include "io/calibration.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/yaml_reader.hpp"
#include "io/csv.hpp"

namespace fusionmap {

Eigen::Matrix3d R_body_optical() {
  // Columns are the optical axes in the body frame: x_o = -y_b, y_o = -z_b, z_o = x_b (SENSORS.md).
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return R;
}

namespace {

Eigen::Isometry3d read_pose(YamlReader r) {
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  std::vector<double> q{0, 0, 0, 1};
  r.require("translation", t);
  r.require("quaternion_xyzw", q);
  if (q.size() != 4) throw r.error("quaternion_xyzw", "must have 4 numbers (x y z w)");
  Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  if (std::abs(quat.norm() - 1.0) > 1e-3) throw r.error("quaternion_xyzw", "must be a unit quaternion");
  r.finish();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = quat.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}


}  // namespace

std::string format_pose(const Eigen::Isometry3d& T) {
  const Eigen::Quaterniond q(T.linear());
  return fmt::format("{{translation: [{:.6f}, {:.6f}, {:.6f}], quaternion_xyzw: [{:.9f}, {:.9f}, {:.9f}, {:.9f}]}}",
                     T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w());
}

void Calibration::validate(const std::string& source) const {
  if (!(wheel_radius_m > 0)) throw ConfigError(source, "wheels.radius_m", "must be > 0");
  if (!(wheelbase_m > 0)) throw ConfigError(source, "wheels.wheelbase_m", "must be > 0");
  if (!(ticks_per_rev > 0)) throw ConfigError(source, "wheels.ticks_per_rev", "must be > 0");
  if (encoder_counter_bits != 0 && (encoder_counter_bits < 8 || encoder_counter_bits > 62)) {
    throw ConfigError(source, "wheels.counter_bits", "must be 0 (no wrap) or 8..62");
  }
  if (camera.width <= 0 || camera.height <= 0) throw ConfigError(source, "camera.width", "image size must be > 0");
  if (!(camera.fx > 0 && camera.fy > 0)) throw ConfigError(source, "camera.fx", "focal lengths must be > 0");
  for (std::size_t i = 0; i < beacons.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (beacons[i].address == beacons[j].address) {
        throw ConfigError(source, fmt::format("ips.beacons[{}].address", i), "duplicate beacon address");
      }
    }
  }
}

Calibration read_calibration(const std::string& path) {
  YamlReader root = YamlReader::from_file(path);
  Calibration c;
  {
    YamlReader ips = root.child("ips");
    ips.read("hedge_address", c.hedge_address);
    ips.read("p_hedge_in_base", c.p_hedge_in_base);
    ips.read("paired_axis_yaw_in_base_rad", c.paired_axis_yaw_in_base_rad);
    if (!std::isfinite(c.paired_axis_yaw_in_base_rad)) throw ips.error("paired_axis_yaw_in_base_rad", "must be finite");
    ips.read("range_scale", c.ips_range_scale);
    if (!(c.ips_range_scale > 0.8 && c.ips_range_scale < 1.2)) throw ips.error("range_scale", "must be in (0.8, 1.2)");
    for (YamlReader b : ips.sequence("beacons")) {
      Beacon beacon;
      b.require("address", beacon.address);
      b.require("p_in_map", beacon.p_in_map);
      b.finish();
      c.beacons.push_back(beacon);
    }
    ips.finish();
  }
  {
    YamlReader w = root.child("wheels");
    w.read("radius_m", c.wheel_radius_m);
    w.read("wheelbase_m", c.wheelbase_m);
    w.read("ticks_per_rev", c.ticks_per_rev);
    w.read("counter_bits", c.encoder_counter_bits);
    w.finish();
  }
  {
    YamlReader imu = root.child("imu");
    if (imu.has("T_base_imu")) c.T_base_imu = read_pose(imu.child("T_base_imu"));
    imu.finish();
  }
  {
    YamlReader cam = root.child("camera");
    if (cam.has("T_base_camera")) c.T_base_camera = read_pose(cam.child("T_base_camera"));
    cam.read("width", c.camera.width);
    cam.read("height", c.camera.height);
    cam.read("fx", c.camera.fx);
    cam.read("fy", c.camera.fy);
    cam.read("cx", c.camera.cx);
    cam.read("cy", c.camera.cy);
    cam.read("depth_scale", c.camera.depth_scale);
    cam.finish();
  }
  root.finish();
  c.validate(path);
  return c;
}

std::string format_calibration(const Calibration& c) {
  std::string s;
  s += "# fusionmap calibration. Frames: REP-105 map / base_link; T_a_b is frame b's pose in frame a.\n";
  s += "# Units: metres, radians. Optical frames: x right, y down, z forward.\n";
  s += "ips:\n";
  s += fmt::format("  hedge_address: {}\n", c.hedge_address);
  s += fmt::format("  p_hedge_in_base: [{:.6f}, {:.6f}, {:.6f}]\n", c.p_hedge_in_base.x(), c.p_hedge_in_base.y(),
                   c.p_hedge_in_base.z());
  if (c.paired_axis_yaw_in_base_rad != 0.0) {
    s += fmt::format("  paired_axis_yaw_in_base_rad: {:.6f}\n", c.paired_axis_yaw_in_base_rad);
  }
  if (c.ips_range_scale != 1.0) {
    s += fmt::format("  range_scale: {:.9f}  # measured distance / true distance (fusionmap calibrate-ips)\n",
                     c.ips_range_scale);
  }
  s += c.beacons.empty() ? "  beacons: []  # none: the ranges carry their anchors (ips_ranges.csv)\n" : "  beacons:\n";
  for (const auto& b : c.beacons) {
    s += fmt::format("    - {{address: {}, p_in_map: [{:.6f}, {:.6f}, {:.6f}]}}\n", b.address, b.p_in_map.x(),
                     b.p_in_map.y(), b.p_in_map.z());
  }
  s += "wheels:\n";
  s += fmt::format("  radius_m: {:.6f}\n  wheelbase_m: {:.6f}\n  ticks_per_rev: {:.6f}\n", c.wheel_radius_m,
                   c.wheelbase_m, c.ticks_per_rev);
  if (c.encoder_counter_bits > 0) {
    s += fmt::format("  counter_bits: {}   # wheels.csv holds the raw counters, which wrap at 2^{}\n",
                     c.encoder_counter_bits, c.encoder_counter_bits);
  }
  s += "imu:\n";
  s += fmt::format("  T_base_imu: {}\n", format_pose(c.T_base_imu));
  s += "camera:\n";
  s += fmt::format("  T_base_camera: {}\n", format_pose(c.T_base_camera));
  s += fmt::format("  width: {}\n  height: {}\n  fx: {:.6f}\n  fy: {:.6f}\n  cx: {:.6f}\n  cy: {:.6f}\n  depth_scale: {:.6f}\n",
                   c.camera.width, c.camera.height, c.camera.fx, c.camera.fy, c.camera.cx, c.camera.cy,
                   c.camera.depth_scale);
  return s;
}

void write_calibration(const std::string& path, const Calibration& c) { write_text_file(path, format_calibration(c)); }

}  // namespace fusionmap
