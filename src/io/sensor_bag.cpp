#include "io/sensor_bag.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/calibration.hpp"
#include "io/dataset.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap {

namespace {

/// The bag's connection ids.
enum SensorConnection : uint32_t { kOdomConn = 1, kImuConn = 2, kIpsConn = 3, kTfStaticConn = 4, kGyroConn = 5, kAccelConn = 6 };

struct Record {
  double t;
  uint32_t connection;
  std::vector<uint8_t> data;
};

/// A base controller's odometry: the dead-reckoned pose and the body twist with its variances.
ros::Odometry odometry_message(double t, const Eigen::Vector3d& pose_xy_yaw, const Eigen::Vector3d& twist,
                               const Eigen::Vector3d& twist_var, const SensorBagOptions& opt) {
  ros::Odometry o;
  o.header.stamp = t;
  o.header.frame_id = opt.odom_frame;
  o.child_frame_id = opt.base_frame;
  o.position = Eigen::Vector3d(pose_xy_yaw.x(), pose_xy_yaw.y(), 0);
  o.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(pose_xy_yaw.z(), Eigen::Vector3d::UnitZ()));
  o.pose_covariance.diagonal() << 1e-2, 1e-2, 1e6, 1e6, 1e6, 1e-1;
  o.linear = Eigen::Vector3d(twist.x(), twist.y(), 0);
  o.angular = Eigen::Vector3d(0, 0, twist.z());
  o.twist_covariance.diagonal() << twist_var.x(), twist_var.y(), 1e6, 1e6, 1e6, twist_var.z();
  return o;
}

/// Wheel odometry between consecutive encoder readings: the base controller's twist and its
/// dead-reckoned pose (midpoint heading).
void add_odometry(const Dataset& d, const SensorBagOptions& opt, std::vector<Record>& out, long& n) {
  const Calibration& c = d.calibration;
  const double m_per_tick = 2.0 * M_PI * c.wheel_radius_m / c.ticks_per_rev;
  double x = 0, y = 0, yaw = 0;
  for (std::size_t k = 1; k < d.wheels.size(); ++k) {
    const WheelTicks &a = d.wheels[k - 1], &b = d.wheels[k];
    const double dt = b.t - a.t;
    if (!(dt > 0)) continue;
    const double ds_l = static_cast<double>(b.left - a.left) * m_per_tick;
    const double ds_r = static_cast<double>(b.right - a.right) * m_per_tick;
    const double ds = 0.5 * (ds_l + ds_r), dyaw = (ds_r - ds_l) / c.wheelbase_m;
    x += ds * std::cos(yaw + 0.5 * dyaw);
    y += ds * std::sin(yaw + 0.5 * dyaw);
    yaw += dyaw;
    const ros::Odometry o = odometry_message(b.t, {x, y, yaw}, {ds / dt, 0, dyaw / dt},
                                             {opt.wheel_speed_var, opt.wheel_speed_var, opt.wheel_yaw_rate_var}, opt);
    out.push_back({b.t, kOdomConn, ros::encode(o)});
    ++n;
  }
}

/// The given body twists, the pose dead-reckoned from them (midpoint heading).
void add_twist_odometry(const std::vector<TwistSample>& twists, const SensorBagOptions& opt, std::vector<Record>& out,
                        long& n) {
  double x = 0, y = 0, yaw = 0, t_prev = twists.empty() ? 0.0 : twists.front().t;
  for (const TwistSample& s : twists) {
    const double dt = std::max(s.t - t_prev, 0.0);
    t_prev = s.t;
    const double dyaw = s.vyaw * dt;
    x += (s.vx * std::cos(yaw + 0.5 * dyaw) - s.vy * std::sin(yaw + 0.5 * dyaw)) * dt;
    y += (s.vx * std::sin(yaw + 0.5 * dyaw) + s.vy * std::cos(yaw + 0.5 * dyaw)) * dt;
    yaw += dyaw;
    const ros::Odometry o =
        odometry_message(s.t, {x, y, yaw}, {s.vx, s.vy, s.vyaw}, {s.vx_var, s.vy_var, s.vyaw_var}, opt);
    out.push_back({s.t, kOdomConn, ros::encode(o)});
    ++n;
  }
}

/// Each gyro and accelerometer sample as its own message (realsense2_camera without unite).
void add_imu_separate(const Dataset& d, const SensorBagOptions& opt, std::vector<Record>& out, long& n) {
  for (const ImuSample& s : d.imu) {
    ros::Imu m;
    m.header.stamp = s.t;
    m.header.frame_id = opt.imu_frame;
    m.orientation_covariance(0, 0) = -1.0;
    const bool gyro = s.kind == ImuKind::kGyro;
    if (gyro) {
      m.angular_velocity = s.v;
      m.angular_velocity_covariance = Eigen::Matrix3d::Identity() * opt.gyro_var;
      m.linear_acceleration_covariance(0, 0) = -1.0;
    } else {
      m.linear_acceleration = s.v;
      m.linear_acceleration_covariance = Eigen::Matrix3d::Identity() * opt.accel_var;
      m.angular_velocity_covariance(0, 0) = -1.0;
    }
    out.push_back({s.t, gyro ? kGyroConn : kAccelConn, ros::encode(m)});
    ++n;
  }
}

/// The gyro's samples with the accelerometer interpolated to their stamps (realsense2_camera's
/// unite_imu_method: linear_interpolation); gyro samples outside the accelerometer's span are left out.
void add_imu(const Dataset& d, const SensorBagOptions& opt, std::vector<Record>& out, long& n) {
  std::vector<const ImuSample*> gyro, accel;
  for (const ImuSample& s : d.imu) (s.kind == ImuKind::kGyro ? gyro : accel).push_back(&s);
  std::size_t j = 0;
  for (const ImuSample* g : gyro) {
    while (j + 1 < accel.size() && accel[j + 1]->t < g->t) ++j;
    if (j + 1 >= accel.size() || accel[j]->t > g->t) continue;
    const ImuSample &a0 = *accel[j], &a1 = *accel[j + 1];
    const double span = a1.t - a0.t;
    const double w = span > 0 ? (g->t - a0.t) / span : 0.0;
    ros::Imu m;
    m.header.stamp = g->t;
    m.header.frame_id = opt.imu_frame;
    m.orientation_covariance(0, 0) = -1.0;  // No orientation: the D435i has no fusion of its own.
    m.angular_velocity = g->v;
    m.angular_velocity_covariance = Eigen::Matrix3d::Identity() * opt.gyro_var;
    m.linear_acceleration = (1.0 - w) * a0.v + w * a1.v;
    m.linear_acceleration_covariance = Eigen::Matrix3d::Identity() * opt.accel_var;
    out.push_back({g->t, kImuConn, ros::encode(m)});
    ++n;
  }
}

void add_ips(const Dataset& d, std::vector<Record>& out, long& n) {
  for (const IpsFix& f : d.ips) {
    ros::HedgePos h;
    h.address = static_cast<uint8_t>(f.address != 0 ? f.address : d.calibration.hedge_address);
    h.timestamp_ms = static_cast<int64_t>(std::llround(f.t_measured() * 1000.0));
    h.x_m = f.p_hedge_in_map.x();
    h.y_m = f.p_hedge_in_map.y();
    h.z_m = f.p_hedge_in_map.z();
    h.flags = f.flags;  // Marvelmind's byte as the device sent it: bit 0 = not valid.
    out.push_back({f.t, kIpsConn, ros::encode(h)});
    ++n;
  }
}

ros::TfMessage imu_mounting(const Calibration& c, double t, const SensorBagOptions& opt) {
  ros::TransformStamped ts;
  ts.header.stamp = t;
  ts.header.frame_id = opt.base_frame;
  ts.child_frame_id = opt.imu_frame;
  ts.translation = c.T_base_imu.translation();
  ts.rotation = Eigen::Quaterniond(c.T_base_imu.linear()).normalized();
  ros::TfMessage m;
  m.transforms.push_back(ts);
  return m;
}

}  // namespace

SensorBagResult write_sensor_bag(const std::string& dataset_dir, const std::string& bag_path,
                                 const SensorBagOptions& opt) {
  DatasetReadOptions ro;
  ro.groundtruth = false;
  ro.ranges = false;
  const Dataset d = read_dataset(dataset_dir, ro);
  SensorBagResult res;
  std::vector<Record> records;
  if (opt.wheel_twist) {
    add_twist_odometry(*opt.wheel_twist, opt, records, res.odometry);
  } else {
    add_odometry(d, opt, records, res.odometry);
  }
  if (opt.imu_separate) {
    add_imu_separate(d, opt, records, res.imu);
  } else {
    add_imu(d, opt, records, res.imu);
  }
  add_ips(d, records, res.ips);
  if (records.empty()) throw Error(fmt::format("{}: no sensor data to write", dataset_dir));
  std::stable_sort(records.begin(), records.end(), [](const Record& a, const Record& b) { return a.t < b.t; });

  BagWriter w(bag_path, opt.write);
  w.add_connection({kOdomConn, opt.odom_topic, "nav_msgs/Odometry", "cd5e73d190d741a2f92e81eda573aca7", ""});
  if (opt.imu_separate) {
    w.add_connection({kGyroConn, opt.gyro_topic, "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", ""});
    w.add_connection({kAccelConn, opt.accel_topic, "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", ""});
  } else {
    w.add_connection({kImuConn, opt.imu_topic, "sensor_msgs/Imu", "6a62c6daae103f4ff57a132d6f95cec2", ""});
  }
  w.add_connection({kIpsConn, opt.ips_topic, "marvelmind_nav/hedge_pos_a", "674512ab330b329e8180ed5adabac64b",
                    ros::hedge_pos_definition(false)});
  w.add_connection({kTfStaticConn, "/tf_static", "tf2_msgs/TFMessage", "94810edda583a504dfda3829e70d7eec", ""});
  w.write(kTfStaticConn, records.front().t, ros::encode(imu_mounting(d.calibration, records.front().t, opt)));
  for (const Record& r : records) w.write(r.connection, r.t, r.data);
  w.close();
  res.bytes = std::filesystem::file_size(bag_path);
  return res;
}

}  // namespace fusionmap
