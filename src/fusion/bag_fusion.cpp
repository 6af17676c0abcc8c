#include "fusion/bag_fusion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/yaml_reader.hpp"
#include "fusion/config_checks.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap::fusion {

namespace {

using S = Full3DState;

void read_source(YamlReader r, BagSource& s, bool imu) {
  r.require("topic", s.topic);
  if (s.topic.empty()) throw r.error("topic", "must name a topic");
  read_mask(r, "config", s.config, true);
  read_rejection_threshold(r, s.rejection_threshold);
  if (imu) r.read("remove_gravitational_acceleration", s.remove_gravitational_acceleration);
  s.T_base_sensor = read_T_base_sensor(r);
  r.finish();
  if (imu) {
    check_mask(r.file(), r.path("config"), s.config,
               {kRlRoll, kRlPitch, kRlYaw, kRlVroll, kRlVpitch, kRlVyaw, kRlAx, kRlAy, kRlAz});
  } else {
    check_mask(r.file(), r.path("config"), s.config,
               {kRlX, kRlY, kRlZ, kRlRoll, kRlPitch, kRlYaw, kRlVx, kRlVy, kRlVz, kRlVroll, kRlVpitch, kRlVyaw, kRlAx,
                kRlAy, kRlAz});
  }
}

/// Every value the filter will use, checked in one place; errors name the key.
void validate(const YamlReader& r, const BagFusionConfig& c) {
  const std::string& f = r.file();
  if (!(c.frequency > 0 && c.frequency <= 1000)) throw ConfigError(f, "frequency", "must be in (0, 1000] Hz");
  if (!(c.sensor_timeout > 0) || !std::isfinite(c.sensor_timeout)) throw ConfigError(f, "sensor_timeout", "must be > 0");
  if (!(c.history_length >= 0 && c.history_length <= 60)) throw ConfigError(f, "history_length", "must be in [0, 60] s");
  if (!(c.max_time_jump > 0)) throw ConfigError(f, "max_time_jump", "must be > 0 s (.inf disables the check)");
  if (!(c.gravitational_acceleration > 0) || !std::isfinite(c.gravitational_acceleration)) {
    throw ConfigError(f, "gravitational_acceleration", "must be finite and > 0");
  }
  check_diagonal(f, "process_noise_covariance", c.process_noise_covariance, 15, true);
  check_diagonal(f, "initial_estimate_covariance", c.initial_estimate_covariance, 15, false);
  if (c.initial_state.size() != 15) {
    throw ConfigError(f, "initial_state", fmt::format("needs 15 values, got {}", c.initial_state.size()));
  }
  check_finite(f, "initial_state", c.initial_state);
  if (c.odometry.empty() && c.imu.empty()) throw ConfigError(f, "odometry", "no source configured");
}

/// A direct measurement of the selected variables among `first .. first + count` (robot_localization
/// order), with the matching block of `cov`. Variances below 1e-9 are raised to 1e-9 and counted.
template <int C>
bool direct(const BagSource& src, int first, const Eigen::Matrix<double, C, 1>& z,
            const Eigen::Matrix<double, C, C>& cov, double t, int sensor, int channel, uint64_t seq,
            Measurement& m, long& repairs) {
  int idx[C], n = 0;
  for (int i = 0; i < C; ++i)
    if (src.config[first + i]) idx[n++] = i;
  if (n == 0) return false;
  m = Measurement();
  m.t = m.t_arrival = t;
  m.sensor = sensor;
  m.channel = channel;
  m.seq = seq;
  m.kind = MeasKind::kDirect;
  m.z.resize(n);
  m.R.resize(n, n);
  for (int a = 0; a < n; ++a) {
    m.z[a] = z[idx[a]];
    m.index[a] = first + idx[a];
    for (int b = 0; b < n; ++b) m.R(a, b) = cov(idx[a], idx[b]);
    if (m.R(a, a) < 0) m.R(a, a) = -m.R(a, a);
    if (m.R(a, a) < 1e-9) {
      m.R(a, a) = 1e-9;
      ++repairs;
    }
  }
  return true;
}

/// A covariance whose first entry is -1: the message does not provide that quantity.
bool absent(const Eigen::Matrix3d& cov) { return std::abs(cov(0, 0) + 1.0) < 1e-9; }

/// The first direct measurement with a finite stamp, value and covariance (ms.size() if none).
std::size_t initial_measurement(const std::vector<Measurement>& ms) {
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.kind == MeasKind::kDirect && std::isfinite(m.t) && m.z.allFinite() && m.R.allFinite()) return i;
  }
  return ms.size();
}

}  // namespace

BagFusionConfig load_bag_fusion_config(const std::string& path) {
  YamlReader r = YamlReader::from_file(path);
  BagFusionConfig c;
  c.source = path;
  bool two_d = false;
  r.read("two_d_mode", two_d);
  if (two_d) throw r.error("two_d_mode", "bag fusion runs the 3D filter; set false");
  r.read("frequency", c.frequency);
  r.read("sensor_timeout", c.sensor_timeout);
  r.read("history_length", c.history_length);
  r.read("gravitational_acceleration", c.gravitational_acceleration);
  r.read("max_time_jump", c.max_time_jump);
  r.read("base_link_frame", c.base_link_frame);
  r.require("process_noise_covariance", c.process_noise_covariance);
  r.require("initial_estimate_covariance", c.initial_estimate_covariance);
  c.initial_state.assign(15, 0.0);
  r.read("initial_state", c.initial_state);
  for (YamlReader s : r.sequence("odometry")) {
    c.odometry.emplace_back();
    read_source(s, c.odometry.back(), false);
  }
  for (YamlReader s : r.sequence("imu")) {
    c.imu.emplace_back();
    read_source(s, c.imu.back(), true);
  }
  r.finish();
  validate(r, c);
  return c;
}

BagFusionRun fuse_bag(const Bag& bag, const BagFusionConfig& cfg) {
  BagFusionRun run;
  std::vector<Measurement> ms;
  std::vector<std::string> names;
  const StaticTransforms tf(bag);
  // Whether a source's messages need taking into base_link (not for base_link itself or no transform found).
  auto needs = [](const Extrinsic& e) { return e.source != "base_link itself" && e.source != "identity (not found)"; };
  int sensor = 0;
  for (const BagSource& src : cfg.odometry) {
    names.push_back(src.topic);
    uint64_t seq = 0;
    std::optional<Extrinsic> ext;
    for (const BagMessage* msg : bag.on_topic(src.topic)) {
      ros::Odometry o = ros::decode_odometry(msg->data);
      if (!ext) {
        ext = resolve_extrinsic(src.topic, o.child_frame_id, cfg.base_link_frame, src.T_base_sensor, tf, std::nullopt);
        run.extrinsics.push_back(*ext);
      }
      if (needs(*ext)) o = odometry_in_base(o, ext->T_base_sensor);
      ++run.messages;
      Measurement m;
      Eigen::Matrix<double, 6, 1> pose;
      pose << o.position, rpy_from_quat(o.orientation);
      if (direct<6>(src, kRlX, pose, o.pose_covariance, o.header.stamp, sensor, 0, seq, m, run.covariance_repairs)) {
        ms.push_back(m);
      }
      Eigen::Matrix<double, 6, 1> twist;
      twist << o.linear, o.angular;
      if (direct<6>(src, kRlVx, twist, o.twist_covariance, o.header.stamp, sensor, 1, seq, m, run.covariance_repairs)) {
        ms.push_back(m);
      }
      ++seq;
    }
    ++sensor;
  }
  for (const BagSource& src : cfg.imu) {
    names.push_back(src.topic);
    uint64_t seq = 0;
    std::optional<Extrinsic> ext;
    for (const BagMessage* msg : bag.on_topic(src.topic)) {
      ros::Imu imu = ros::decode_imu(msg->data);
      if (!ext) {
        ext = resolve_extrinsic(src.topic, imu.header.frame_id, cfg.base_link_frame, src.T_base_sensor, tf,
                                cfg.calibration_T_base_imu);
        run.extrinsics.push_back(*ext);
      }
      if (needs(*ext)) imu = imu_in_base(imu, ext->T_base_sensor);
      ++run.messages;
      // sensor_msgs/Imu: a first covariance entry of -1 means "this part is not provided".
      const bool has_orientation = !absent(imu.orientation_covariance);
      const bool has_rates = !absent(imu.angular_velocity_covariance);
      const bool has_accel = !absent(imu.linear_acceleration_covariance);
      run.absent_imu_parts += !has_orientation + !has_rates + !has_accel;
      Measurement m;
      if (has_orientation &&
          direct<3>(src, kRlRoll, rpy_from_quat(imu.orientation.normalized()), imu.orientation_covariance,
                    imu.header.stamp, sensor, 0, seq, m, run.covariance_repairs)) {
        ms.push_back(m);
      }
      if (has_rates && direct<3>(src, kRlVroll, imu.angular_velocity, imu.angular_velocity_covariance,
                                 imu.header.stamp, sensor, 1, seq, m, run.covariance_repairs)) {
        ms.push_back(m);
      }
      Eigen::Vector3d acc = imu.linear_acceleration;
      const bool gravity_from_message = src.remove_gravitational_acceleration && has_orientation;
      if (gravity_from_message) {
        // Gravity's reaction as the IMU sees it, from the message's own orientation.
        acc -= imu.orientation.normalized().conjugate() * Eigen::Vector3d(0, 0, cfg.gravitational_acceleration);
      }
      if (has_accel && direct<3>(src, kRlAx, acc, imu.linear_acceleration_covariance, imu.header.stamp, sensor, 2,
                                 seq, m, run.covariance_repairs)) {
        if (src.remove_gravitational_acceleration && !has_orientation) {
          // No orientation in the message: gravity comes off through the filter's own roll and
          // pitch (robot_localization uses its state's orientation the same way).
          m.kind = MeasKind::kAccelGravity;
          m.gravity_mps2 = cfg.gravitational_acceleration;
        }
        ms.push_back(m);
      }
      ++seq;
    }
    ++sensor;
  }
  if (ms.empty()) throw Error("bag fusion: no message on the configured topics");
  std::stable_sort(ms.begin(), ms.end(), process_before);

  // robot_localization initialises from its first measurement: the fused variables take the
  // measured values and covariance; that measurement is not also used as a correction. Here it is
  // the first direct one with finite values (a NaN would otherwise poison the state for good).
  Vec<15> x0;
  Mat<15> P0 = Mat<15>::Zero(), Q = Mat<15>::Zero();
  for (int i = 0; i < 15; ++i) {
    x0[i] = cfg.initial_state[i];
    P0(i, i) = cfg.initial_estimate_covariance[i];
    Q(i, i) = cfg.process_noise_covariance[i];
  }
  const std::size_t i0 = initial_measurement(ms);
  if (i0 == ms.size()) throw Error("bag fusion: no message gives a finite value to start the filter from");
  const Measurement& first = ms[i0];
  for (int a = 0; a < first.z.size(); ++a) {
    x0[first.index[a]] = first.z[a];
    for (int b = 0; b < first.z.size(); ++b) P0(first.index[a], first.index[b]) = first.R(a, b);
  }
  EngineOptions eo;
  eo.history_length_s = cfg.history_length;
  eo.max_time_jump_s = cfg.max_time_jump;
  eo.sensor_names = names;
  for (const auto& s : cfg.odometry) eo.rejection_threshold.push_back(s.rejection_threshold);
  for (const auto& s : cfg.imu) eo.rejection_threshold.push_back(s.rejection_threshold);
  FusionEngine<Full3DMotionModel> engine(eo);
  engine.initialize(x0, P0, Q, first.t);

  const double period = 1.0 / cfg.frequency;
  long k = static_cast<long>(std::ceil(first.t / period));
  auto emit = [&](double t) {
    Vec<15> x;
    Mat<15> P;
    engine.estimate_at(t, x, P);
    run.filtered.push_back({t, x.segment<3>(S::kX), quat_from_rpy(x[S::kRoll], x[S::kPitch], x[S::kYaw])});
  };
  for (std::size_t i = i0 + 1; i < ms.size(); ++i) {
    while (k * period < ms[i].t) emit(static_cast<double>(k++) * period);
    engine.push(ms[i]);
  }
  run.final_state = engine.ekf().x();
  run.final_covariance = engine.ekf().P();
  run.final_time = engine.time();
  run.stats = engine.stats();
  return run;
}

}  // namespace fusionmap::fusion
