#pragma once
// calibration.yaml of a dataset: where the sensors are. Frames follow REP-105 (map, odom,
// base_link); T_a_b is the pose of frame b in frame a (maps points in b to a).
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace fusionmap {

struct Beacon {
  int address = 0;                                  ///< The beacon's radio address (Marvelmind numbering).
  Eigen::Vector3d p_in_map = Eigen::Vector3d::Zero();  ///< Beacon position in the map frame, m.
};

struct CameraIntrinsics {
  int width = 640;        ///< Image width, px.
  int height = 480;       ///< Image height, px.
  double fx = 617.0;      ///< Focal length x, px (SENSORS.md: D435 colour at 640x480).
  double fy = 617.0;      ///< Focal length y, px.
  double cx = 325.0;      ///< Principal point x, px.
  double cy = 242.0;      ///< Principal point y, px.
  double depth_scale = 1000.0;  ///< Depth image units per metre (1000: 1 mm per unit).
};

struct Calibration {
  std::vector<Beacon> beacons;                      ///< The stationary IPS beacons on the walls.
  int hedge_address = 5;                            ///< Address of the mobile beacon on the robot.
  Eigen::Vector3d p_hedge_in_base = Eigen::Vector3d(0.0, 0.0, 0.30);  ///< Mobile beacon lever arm, m.
  /// Paired mobile beacons: the direction, in base_link, of the axis whose map heading the IPS
  /// reports (ips_heading.csv); base_link's yaw is the reported heading minus this, rad.
  double paired_axis_yaw_in_base_rad = 0.0;
  /// The IPS's distances read this many times the true ones (the speed of sound's error from the
  /// air temperature; `fusionmap calibrate-ips` estimates it): ranges are divided by it. 1 = none.
  double ips_range_scale = 1.0;
  Eigen::Isometry3d T_base_imu = Eigen::Isometry3d::Identity();     ///< IMU (optical axes) in base_link.
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();  ///< Colour camera optical frame in base_link.
  CameraIntrinsics camera;
  double wheel_radius_m = 0.035;   ///< Nominal wheel radius, m.
  double wheelbase_m = 0.23;       ///< Nominal distance between the wheels' contact points, m.
  double ticks_per_rev = 2578.33;  ///< Encoder ticks per wheel revolution.
  /// Width of the encoder counters in wheels.csv, bits: they wrap at 2^bits and the reader
  /// unwraps them. 0 = cumulative counts that never wrap.
  int encoder_counter_bits = 0;

  /// Throws ConfigError (naming `source` and the key) when a value is impossible.
  void validate(const std::string& source) const;
};

/// Rotation of an optical frame (x right, y down, z forward) in a REP-103 body frame.
Eigen::Matrix3d R_body_optical();

Calibration read_calibration(const std::string& path);
std::string format_calibration(const Calibration& c);
/// A pose as calibration.yaml writes it: {translation: [...], quaternion_xyzw: [...]}.
std::string format_pose(const Eigen::Isometry3d& T);
void write_calibration(const std::string& path, const Calibration& c);

}  // namespace fusionmap
