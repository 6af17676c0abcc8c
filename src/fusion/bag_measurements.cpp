#include "fusion/bag_measurements.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "io/ros_msgs.hpp"

namespace fusionmap::fusion {

namespace {

/// A direct measurement of the selected variables among `first .. first + count` (robot_localization
/// order), with the matching block of `cov`. Variances below 1e-9 are raised to 1e-9 and counted.
template <int C>
bool direct(const std::array<bool, kRlCount>& mask, int first, const Eigen::Matrix<double, C, 1>& z,
            const Eigen::Matrix<double, C, C>& cov, double t, int sensor, int channel, uint64_t seq,
            Measurement& m, long& repairs) {
  int idx[C], n = 0;
  for (int i = 0; i < C; ++i)
    if (mask[first + i]) idx[n++] = i;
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


/// two_d_mode: removes the components of z, roll, pitch, vz, vroll, vpitch and az from a
/// measurement of state variables; false when none is left.
bool keep_planar_components(Measurement& m) {
  if (m.kind != MeasKind::kDirect && m.kind != MeasKind::kAccelGravity) return true;
  const int n = static_cast<int>(m.z.size());
  int keep[kMaxMeasDim], k = 0;
  for (int a = 0; a < n; ++a) {
    const int i = m.index[a];
    const bool three_d = i == kRlZ || i == kRlRoll || i == kRlPitch || i == kRlVz || i == kRlVroll ||
                         i == kRlVpitch || i == kRlAz;
    if (!three_d) keep[k++] = a;
  }
  if (k == n) return true;
  if (k == 0) return false;
  MeasVec z(k);
  MeasMat R(k, k);
  std::array<int, kMaxMeasDim> index{};
  for (int a = 0; a < k; ++a) {
    z[a] = m.z[keep[a]];
    index[a] = m.index[keep[a]];
    for (int b = 0; b < k; ++b) R(a, b) = m.R(keep[a], keep[b]);
  }
  m.z = z;
  m.R = R;
  m.index = index;
  return true;
}

/// Whether a source's messages need taking into base_link (not for base_link itself or no transform found).
bool needs(const Extrinsic& e) { return e.source != "base_link itself" && e.source != "identity (not found)"; }

/// A measurement of a model kind (not kDirect) with a diagonal covariance.
Measurement model_measurement(MeasKind kind, double t, int sensor, int channel, uint64_t seq, const MeasVec& z, double var) {
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = sensor;
  m.channel = channel;
  m.seq = seq;
  m.kind = kind;
  m.z = z;
  m.R = MeasMat::Identity(z.size(), z.size()) * var;
  return m;
}

}  // namespace

std::vector<SourceRef> configured_sources(const BagFusionConfig& cfg) {
  const std::pair<const std::vector<BagSource>*, SourceKind> lists[] = {
      {&cfg.odometry, SourceKind::kOdometry}, {&cfg.imu, SourceKind::kImu}, {&cfg.pose, SourceKind::kPose},
      {&cfg.twist, SourceKind::kTwist},       {&cfg.ips, SourceKind::kIps}, {&cfg.range, SourceKind::kRange}};
  std::vector<SourceRef> out;
  for (const auto& [list, kind] : lists) {
    for (const BagSource& s : *list) out.push_back({kind, &s, static_cast<int>(out.size())});
  }
  return out;
}

SourceConverter::SourceConverter(const SourceRef& ref, const BagFusionConfig& cfg, const StaticTransforms& tf)
    : ref_(ref), cfg_(cfg), tf_(tf) {}

const Extrinsic& SourceConverter::extrinsic(BagFusionRun& run, const std::string& frame,
                                            const std::optional<Eigen::Isometry3d>& from_calibration) {
  if (!ext_) {
    const BagSource& src = *ref_.source;
    Extrinsic e = resolve_extrinsic(src.topic, frame, cfg_.base_link_frame, src.T_base_sensor, tf_, from_calibration);
    if (e.source == "identity (not found)") {
      if (wait_for_mounting_) throw MountingPending{src.topic, frame};
      if (gave_up_waiting_) e.source = "identity (not found: /tf_static did not place it in time)";
    }
    ext_ = e;
    run.extrinsics.push_back(*ext_);
  }
  return *ext_;
}

bool source_accepts(SourceKind kind, const std::string& type) {
  switch (kind) {
    case SourceKind::kOdometry: return type == "nav_msgs/Odometry";
    case SourceKind::kImu: return type == "sensor_msgs/Imu";
    case SourceKind::kPose: return type == "geometry_msgs/PoseWithCovarianceStamped";
    case SourceKind::kTwist: return type == "geometry_msgs/TwistWithCovarianceStamped";
    case SourceKind::kIps: return type == "marvelmind_nav/hedge_pos_a" || type == "marvelmind_nav/hedge_pos_ang";
    case SourceKind::kRange: return type == "sensor_msgs/Range";
  }
  return false;
}

const char* source_type_names(SourceKind kind) {
  switch (kind) {
    case SourceKind::kOdometry: return "nav_msgs/Odometry";
    case SourceKind::kImu: return "sensor_msgs/Imu";
    case SourceKind::kPose: return "geometry_msgs/PoseWithCovarianceStamped";
    case SourceKind::kTwist: return "geometry_msgs/TwistWithCovarianceStamped";
    case SourceKind::kIps: return "marvelmind_nav/hedge_pos_a or hedge_pos_ang";
    case SourceKind::kRange: return "sensor_msgs/Range";
  }
  return "?";
}

void SourceConverter::convert(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  if (!source_accepts(ref_.kind, msg.type)) {
    throw Error(fmt::format("bag fusion: source {} has a message of type {}, not {}", ref_.source->topic, msg.type,
                            source_type_names(ref_.kind)));
  }
  const std::size_t before = out.size();
  switch (ref_.kind) {
    case SourceKind::kOdometry: odometry(msg, run, out); break;
    case SourceKind::kImu: imu(msg, run, out); break;
    case SourceKind::kPose: pose(msg, run, out); break;
    case SourceKind::kTwist: twist(msg, run, out); break;
    case SourceKind::kIps: hedge(msg, run, out); break;
    case SourceKind::kRange: range(msg, run, out); break;
  }
  const bool planar_kind = ref_.kind != SourceKind::kIps && ref_.kind != SourceKind::kRange;
  if (cfg_.two_d_mode && planar_kind && out.size() > before) {
    // robot_localization's forceTwoD replaces the 3D variables of every measurement by 0 with
    // variance 1e-6: here they leave the measurement, and the pins measure them.
    const double t = out.back().t;
    auto end = std::remove_if(out.begin() + static_cast<std::ptrdiff_t>(before), out.end(),
                              [](Measurement& m) { return !keep_planar_components(m); });
    out.erase(end, out.end());
    pin_to_plane(t, out);
  }
  ++seq_;
}

double SourceConverter::part_gate(int part) const {
  const double g = ref_.source->part_rejection_threshold[part];
  return std::isnan(g) ? ref_.source->rejection_threshold : g;
}

void SourceConverter::pin_to_plane(double t, std::vector<Measurement>& out) const {
  // robot_localization's forceTwoD: the 3D variables measured as 0 with variance 1e-6 beside
  // every part it fuses. Here once per message, in two measurements, ungated.
  const std::pair<int, std::vector<int>> pins[] = {{kChannelPlanePose, {kRlZ, kRlRoll, kRlPitch}},
                                                    {kChannelPlaneTwist, {kRlVz, kRlVroll, kRlVpitch, kRlAz}}};
  for (const auto& [channel, vars] : pins) {
    Measurement m = model_measurement(MeasKind::kDirect, t, ref_.sensor, channel, seq_,
                                      MeasVec::Zero(static_cast<int>(vars.size())), 1e-6);
    for (std::size_t a = 0; a < vars.size(); ++a) m.index[a] = vars[a];
    m.rejection_threshold = kNoGate;
    out.push_back(m);
  }
}

void SourceConverter::pose_part(const Eigen::Isometry3d& T_world_base, const Eigen::Matrix<double, 6, 6>& cov,
                                double t, BagFusionRun& run, std::vector<Measurement>& out) {
  const BagSource& src = *ref_.source;
  Measurement m;
  if (src.differential) {
    // robot_localization: the motion since the previous message in the previous pose's frame
    // (base_link), over the time between them; its covariance is the two poses' summed and
    // multiplied by dt, as robot_localization computes it. The first message only remembers.
    std::optional<PoseMemory> prev = previous_;
    previous_ = PoseMemory{T_world_base, cov, t};
    if (!prev) return;
    const double dt = t - prev->t;
    if (!(dt > 0)) {
      ++run.differential_skipped;
      return;
    }
    const Eigen::Isometry3d delta = prev->T_world_base.inverse() * T_world_base;
    Eigen::Matrix<double, 6, 1> v;
    v << delta.translation() / dt, rpy_from_quat(Eigen::Quaterniond(delta.linear())) / dt;
    std::array<bool, kRlCount> mask{};
    for (int i = 0; i < 6; ++i) mask[kRlVx + i] = src.config[kRlX + i];
    const Eigen::Matrix<double, 6, 6> cov_v = (cov + prev->cov) * dt;
    if (direct<6>(mask, kRlVx, v, cov_v, t, ref_.sensor, kChannelDifferential, seq_, m, run.covariance_repairs)) {
      m.rejection_threshold = part_gate(0);
      out.push_back(m);
    }
    return;
  }
  Eigen::Isometry3d T = T_world_base;
  if (src.relative) {
    // robot_localization: the first message is the zero point of all that follow.
    if (!zero_) zero_ = T_world_base;
    T = zero_->inverse() * T_world_base;
  }
  Eigen::Matrix<double, 6, 1> z;
  z << T.translation(), rpy_from_quat(Eigen::Quaterniond(T.linear()));
  if (direct<6>(src.config, kRlX, z, cov, t, ref_.sensor, kChannelPose, seq_, m, run.covariance_repairs)) {
    m.rejection_threshold = part_gate(0);
    out.push_back(m);
  }
}

void SourceConverter::odometry(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const BagSource& src = *ref_.source;
  ros::Odometry o = ros::decode_odometry(msg.data);
  if (needs(extrinsic(run, o.child_frame_id))) o = odometry_in_base(o, ext_->T_base_sensor);
  ++run.messages;
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = o.orientation.normalized().toRotationMatrix();
  T.translation() = o.position;
  pose_part(T, o.pose_covariance, o.header.stamp, run, out);
  Measurement m;
  Eigen::Matrix<double, 6, 1> twist;
  twist << o.linear, o.angular;
  if (direct<6>(src.config, kRlVx, twist, o.twist_covariance, o.header.stamp, ref_.sensor, kChannelTwist, seq_, m,
                run.covariance_repairs)) {
    m.rejection_threshold = part_gate(1);
    out.push_back(m);
  }
}

void SourceConverter::imu(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const BagSource& src = *ref_.source;
  ros::Imu imu = ros::decode_imu(msg.data);
  if (needs(extrinsic(run, imu.header.frame_id, cfg_.calibration_T_base_imu))) {
    imu = imu_in_base(imu, ext_->T_base_sensor);
  }
  ++run.messages;
  // sensor_msgs/Imu: a first covariance entry of -1 means "this part is not provided".
  const bool has_orientation = !ros::covariance_absent(imu.orientation_covariance);
  const bool has_rates = !ros::covariance_absent(imu.angular_velocity_covariance);
  const bool has_accel = !ros::covariance_absent(imu.linear_acceleration_covariance);
  run.absent_imu_parts += !has_orientation + !has_rates + !has_accel;
  const double t = imu.header.stamp;
  const int sensor = ref_.sensor;
  Measurement m;
  if (has_orientation) {
    // The orientation as a pose part (position unused: an IMU source cannot select x, y, z).
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = imu.orientation.normalized().toRotationMatrix();
    Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Identity();
    cov.bottomRightCorner<3, 3>() = imu.orientation_covariance;
    pose_part(T, cov, t, run, out);
  }
  if (has_rates && direct<3>(src.config, kRlVroll, imu.angular_velocity, imu.angular_velocity_covariance, t, sensor,
                             kChannelTwist, seq_, m, run.covariance_repairs)) {
    m.rejection_threshold = part_gate(1);
    out.push_back(m);
  }
  Eigen::Vector3d acc = imu.linear_acceleration;
  if (src.remove_gravitational_acceleration && has_orientation) {
    // Gravity's reaction as the IMU sees it, from the message's own orientation.
    acc -= imu.orientation.normalized().conjugate() * Eigen::Vector3d(0, 0, cfg_.gravitational_acceleration);
  }
  if (has_accel && direct<3>(src.config, kRlAx, acc, imu.linear_acceleration_covariance, t, sensor,
                             kChannelAcceleration, seq_, m, run.covariance_repairs)) {
    m.rejection_threshold = part_gate(2);
    if (src.remove_gravitational_acceleration && !has_orientation) {
      // No orientation in the message: gravity comes off through the filter's own roll and
      // pitch (robot_localization uses its state's orientation the same way).
      m.kind = MeasKind::kAccelGravity;
      m.gravity_mps2 = cfg_.gravitational_acceleration;
    }
    out.push_back(m);
  }
}

void SourceConverter::pose(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const ros::PoseWithCovarianceStamped p = ros::decode_pose_with_covariance(msg.data);
  // The pose is in header.frame_id: robot_localization takes it into the estimate's world frame
  // through tf. Here /tf_static connects the two, or live the dynamic /tf at the pose's stamp
  // (set_transform_lookup). A frame neither places waits as a missing mounting does (live input,
  // mounting_wait), and is then skipped and counted, never fused as if it were the world frame.
  const std::string& frame = p.header.frame_id;
  Eigen::Isometry3d T_world_frame = Eigen::Isometry3d::Identity();
  if (!frame.empty() && frame != cfg_.world_frame) {
    std::optional<Eigen::Isometry3d> T = tf_.lookup(cfg_.world_frame, frame);
    if (!T && lookup_) T = lookup_(cfg_.world_frame, frame, p.header.stamp);
    if (!T) {
      if (wait_for_mounting_) throw MountingPending{ref_.source->topic, frame};
      ++run.messages;
      ++run.pose_frame_unknown;
      run.pose_frames_unknown.insert(frame);
      return;
    }
    T_world_frame = *T;
  }
  ++run.messages;
  // The pose is of the sensor; base_link's is T_world_frame T_frame_sensor T_base_sensor^-1.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = p.orientation.normalized().toRotationMatrix();
  T.translation() = p.position;
  T = T_world_frame * T * extrinsic(run, "").T_base_sensor.inverse();
  // The covariance (x y z, roll pitch yaw) turned with the frame, as robot_localization rotates it.
  Eigen::Matrix<double, 6, 6> J = Eigen::Matrix<double, 6, 6>::Zero();
  J.topLeftCorner<3, 3>() = T_world_frame.linear();
  J.bottomRightCorner<3, 3>() = T_world_frame.linear();
  pose_part(T, J * p.covariance * J.transpose(), p.header.stamp, run, out);
}

void SourceConverter::twist(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const ros::TwistWithCovarianceStamped t = ros::decode_twist_with_covariance(msg.data);
  extrinsic(run, t.header.frame_id);  // Resolved (or pending) before the message counts.
  ++run.messages;
  // As an odometry message's twist, in its header's frame.
  ros::Odometry o;
  o.header = t.header;
  o.child_frame_id = t.header.frame_id;
  o.linear = t.linear;
  o.angular = t.angular;
  o.twist_covariance = t.covariance;
  if (needs(extrinsic(run, t.header.frame_id))) o = odometry_in_base(o, ext_->T_base_sensor);
  Eigen::Matrix<double, 6, 1> z;
  z << o.linear, o.angular;
  Measurement m;
  if (direct<6>(ref_.source->config, kRlVx, z, o.twist_covariance, t.header.stamp, ref_.sensor, kChannelTwist, seq_, m,
                run.covariance_repairs)) {
    m.rejection_threshold = part_gate(1);
    out.push_back(m);
  }
}

void SourceConverter::hedge(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const BagSource& src = *ref_.source;
  const bool with_angle = msg.type == "marvelmind_nav/hedge_pos_ang";
  if (seq_ == 0) ros::check_hedge_pos_definition(msg.definition, with_angle, src.topic);
  const ros::HedgePos h = ros::decode_hedge_pos(msg.data, with_angle);
  ++run.messages;
  if (src.address >= 0 && h.address != src.address) {
    ++run.ips_other_address;
    return;
  }
  if (h.flags & 0x01) {
    ++run.ips_invalid;
    return;
  }
  // The message has no header: its time is when it was recorded (or received), less the
  // configured latency; timestamp_ms is the device's clock.
  const double t = msg.t_receipt - src.delay_s;
  const Extrinsic& e = extrinsic(run, "");
  if ((src.config[kRlX] || src.config[kRlY]) && cfg_.place_at_first_fix && !placed_) {
    // Placed in the map by its first fix: x, y of base_link, the lever arm's rotation unknown
    // yet (its length goes into the variance). Channel -1: before the fix itself.
    const Eigen::Vector3d lever = e.T_base_sensor.translation();
    Measurement m = model_measurement(MeasKind::kReset, t, ref_.sensor, -1, seq_,
                                      Eigen::Vector2d(h.x_m - lever.x(), h.y_m - lever.y()),
                                      src.noise_m * src.noise_m + lever.head<2>().squaredNorm());
    m.index[0] = kRlX;
    m.index[1] = kRlY;
    out.push_back(m);
    placed_ = true;
  }
  if (src.config[kRlX] || src.config[kRlY]) {
    Measurement m = model_measurement(MeasKind::kIpsPosition, t, ref_.sensor, 0, seq_, Eigen::Vector2d(h.x_m, h.y_m),
                                      src.noise_m * src.noise_m);
    m.lever = e.T_base_sensor.translation();
    out.push_back(m);
  }
  // Paired beacons: the axis heading, in degrees, minus the axis's yaw on the robot.
  if (with_angle && src.config[kRlYaw]) {
    const double yaw =
        wrap_angle(*h.angle_deg * kPi / 180.0 - rpy_from_quat(Eigen::Quaterniond(e.T_base_sensor.linear())).z());
    Measurement m = model_measurement(MeasKind::kDirect, t, ref_.sensor, 1, seq_, MeasVec::Constant(1, yaw),
                                      src.heading_noise_rad * src.heading_noise_rad);
    m.index[0] = kRlYaw;
    out.push_back(m);
  }
}

void SourceConverter::range(const SourceMessage& msg, BagFusionRun& run, std::vector<Measurement>& out) {
  const BagSource& src = *ref_.source;
  const ros::Range r = ros::decode_range(msg.data);
  ++run.messages;
  if (!(r.range >= r.min_range && r.range <= r.max_range)) {
    ++run.ranges_out_of_limits;
    return;
  }
  // The anchor is the message's frame: from the config, else from /tf_static.
  Eigen::Vector3d anchor;
  if (auto it = src.anchors.find(r.header.frame_id); it != src.anchors.end()) {
    anchor = it->second;
  } else if (auto T = tf_.lookup(cfg_.world_frame, r.header.frame_id)) {
    anchor = T->translation();
  } else {
    throw Error(fmt::format("bag fusion: range source {}: anchor frame '{}' is neither in its anchors nor in the "
                            "/tf_static transforms from '{}'", src.topic, r.header.frame_id, cfg_.world_frame));
  }
  const int channel = channel_of_.emplace(r.header.frame_id, static_cast<int>(channel_of_.size())).first->second;
  Measurement m = model_measurement(MeasKind::kRange, r.header.stamp, ref_.sensor, channel, seq_,
                                    MeasVec::Constant(1, r.range), src.noise_m * src.noise_m);
  m.anchor = anchor;
  m.lever = extrinsic(run, "").T_base_sensor.translation();
  out.push_back(m);
}

}  // namespace fusionmap::fusion
