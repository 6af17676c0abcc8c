#include "fusion/preprocess.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/angles.hpp"
#include "fusion/stamp_dejitter.hpp"
#include "fusion/yaw_acceleration.hpp"

namespace fusionmap::fusion {

namespace {

Measurement make(double t, double t_arrival, int sensor, uint64_t seq, MeasKind kind, int dim) {
  Measurement m;
  m.t = t;
  m.t_arrival = t_arrival;
  m.sensor = sensor;
  m.seq = seq;
  m.kind = kind;
  m.z.setZero(dim);
  m.R.setZero(dim, dim);
  return m;
}

void add_ips(const Dataset& d, const FusionConfig& cfg, const Mounts& mounts, PreprocessReport& rep,
             std::vector<Measurement>& out) {
  uint64_t seq = 0;
  for (const IpsFix& f : d.ips) {
    if (!f.valid()) {
      ++rep.ips_invalid;
      continue;
    }
    out.push_back(ips_fix_measurement(f, cfg, mounts, seq++));
  }
}

void add_ranges(const Dataset& d, const FusionConfig& cfg, const Mounts& mounts, PreprocessReport& rep,
                std::vector<Measurement>& out) {
  std::map<int, Eigen::Vector3d> beacons;
  for (const Beacon& b : d.calibration.beacons) beacons[b.address] = b.p_in_map;
  const double var = cfg.ips.range_noise_m * cfg.ips.range_noise_m;
  uint64_t seq = 0;
  for (const IpsRange& r : d.ips_ranges) {
    if (!r.valid) {
      ++rep.ranges_not_heard;
      continue;
    }
    const auto it = beacons.find(r.beacon_address);
    if (!r.anchor_in_map && it == beacons.end()) {
      ++rep.ips_unknown_beacon;
      continue;
    }
    const double delay = (cfg.ips.delay_from_data ? r.time_since_emission_s : cfg.ips.delay_s) + cfg.ips.host_delay_s;
    Measurement m = make(r.t - delay, r.t, kSensorIps, seq++, MeasKind::kRange, 1);
    m.channel = r.beacon_address;
    m.z << r.distance_m / d.calibration.ips_range_scale;
    m.R(0, 0) = r.variance_m2 > 0 ? r.variance_m2 : var;
    m.lever = mounts.p_hedge_in_base;
    m.anchor = r.anchor_in_map ? *r.anchor_in_map : it->second;
    out.push_back(m);
  }
}

void add_ips_heading(const Dataset& d, const FusionConfig& cfg, const Mounts& mounts, std::vector<Measurement>& out) {
  uint64_t seq = 0;
  for (const IpsHeading& h : d.ips_heading) out.push_back(ips_heading_measurement(h, cfg, mounts, seq++));
}

void add_wheels(const Dataset& d, const FusionConfig& cfg, PreprocessReport& rep, std::vector<Measurement>& out) {
  const Calibration& c = d.calibration;
  const double m_per_tick = 2.0 * kPi * c.wheel_radius_m / c.ticks_per_rev;
  const int vars[3] = {kRlVx, kRlVy, kRlVyaw};
  const double sig[3] = {cfg.wheels.vx_noise_mps, cfg.wheels.vy_noise_mps, cfg.wheels.vyaw_noise_radps};
  int dim = 0;
  for (int v : vars) dim += cfg.wheels.config[v] ? 1 : 0;
  if (dim == 0) return;
  // The sampling instants, recovered from the arrival stamps (fusion/stamp_dejitter.hpp).
  std::vector<double> t_sample(d.wheels.size());
  for (std::size_t k = 0; k < d.wheels.size(); ++k) t_sample[k] = d.wheels[k].t;
  if (cfg.wheels.dejitter_stamps) {
    const DejitteredStamps dj = dejitter_stamps(t_sample);
    t_sample = dj.t;
    rep.wheel_period_s = dj.period_s;
  }
  uint64_t seq = 0;
  for (std::size_t k = 1; k < d.wheels.size(); ++k) {
    const WheelTicks& a = d.wheels[k - 1];
    const WheelTicks& b = d.wheels[k];
    const double dt = t_sample[k] - t_sample[k - 1];
    if (!(dt > 0)) {
      ++rep.wheel_nonpositive_dt;
      continue;
    }
    const double dl = static_cast<double>(b.left - a.left) * m_per_tick;
    const double dr = static_cast<double>(b.right - a.right) * m_per_tick;
    const double values[3] = {0.5 * (dl + dr) / dt, 0.0, (dr - dl) / (c.wheelbase_m * dt)};
    // The mean velocity over the interval is the velocity at its midpoint (to second order).
    Measurement m = make(0.5 * (t_sample[k - 1] + t_sample[k]), b.t, kSensorWheels, seq++, MeasKind::kWheelTwist, dim);
    int i = 0;
    for (int j = 0; j < 3; ++j) {
      if (!cfg.wheels.config[vars[j]]) continue;
      m.z[i] = values[j];
      m.R(i, i) = sig[j] * sig[j];
      m.index[i] = PlanarState::from_rl(vars[j]);
      ++i;
    }
    out.push_back(m);
  }
}

}  // namespace

void push_wheel_twist(const FusionConfig& cfg, double t, uint64_t seq, const Eigen::Vector3d& v, const Eigen::Matrix3d& C,
                      std::vector<Measurement>& out) {
  const int vars[3] = {kRlVx, kRlVy, kRlVyaw};
  int pick[3], dim = 0;
  for (int j = 0; j < 3; ++j)
    if (cfg.wheels.config[vars[j]]) pick[dim++] = j;
  if (dim == 0) return;
  Measurement m = make(t, t, kSensorWheels, seq, MeasKind::kWheelTwist, dim);
  for (int i = 0; i < dim; ++i) {
    m.z[i] = v[pick[i]];
    m.index[i] = PlanarState::from_rl(vars[pick[i]]);
    for (int k = 0; k < dim; ++k) m.R(i, k) = C(pick[i], pick[k]);
  }
  out.push_back(m);
}

namespace {

/// Left and right wheel speeds: vx = (l + r) / 2, vyaw = (r - l) / b, with their variances
/// propagated (and the correlation when the two differ); vy = 0 with the configured noise.
void add_wheel_speeds(const Dataset& d, const FusionConfig& cfg, std::vector<Measurement>& out) {
  const double b = d.calibration.wheelbase_m;
  const bool interval = cfg.wheels.speeds_stamp == "end_of_interval";
  uint64_t seq = 0;
  for (std::size_t k = 0; k < d.wheel_speeds.size(); ++k) {
    const WheelSpeeds& w = d.wheel_speeds[k];
    // A row that covers the interval before its stamp describes the interval's midpoint; the
    // first row's interval is taken as long as the second's.
    double t = w.t;
    if (interval && d.wheel_speeds.size() > 1) {
      const double prev = k > 0 ? d.wheel_speeds[k - 1].t : w.t - (d.wheel_speeds[1].t - d.wheel_speeds[0].t);
      t = 0.5 * (prev + w.t);
    }
    const Eigen::Vector3d v(0.5 * (w.left_mps + w.right_mps), 0.0, (w.right_mps - w.left_mps) / b);
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    C(0, 0) = 0.25 * (w.left_var + w.right_var);
    C(2, 2) = (w.left_var + w.right_var) / (b * b);
    C(0, 2) = C(2, 0) = 0.5 * (w.right_var - w.left_var) / b;
    C(1, 1) = w.lateral_var > 0 ? w.lateral_var : cfg.wheels.vy_noise_mps * cfg.wheels.vy_noise_mps;
    push_wheel_twist(cfg, t, seq++, v, C, out);
  }
}

void add_body_twist(const Dataset& d, const FusionConfig& cfg, std::vector<Measurement>& out) {
  uint64_t seq = 0;
  for (const TwistSample& s : d.body_twist) push_body_twist(s, cfg, seq++, out);
}

}  // namespace

/// Mean gyro and accel (base_link) over the initial rest: from the first IMU sample until the wheels
/// first turn, at most `calibrate_at_rest_s` and at least kMinRest seconds.
/// `imu`: the dataset's IMU samples in time order.
void calibrate_imu(const Dataset& d, const std::vector<ImuSample>& imu, const FusionConfig& cfg,
                   const Eigen::Matrix3d& R_base_imu, PreprocessReport& rep) {
  constexpr double kMinRest = 0.25;
  if (cfg.imu.calibrate_at_rest_s <= 0 || imu.empty()) {
    rep.imu_calibration_note = "off";
    return;
  }
  const double t0 = imu.front().t;
  double window = cfg.imu.calibrate_at_rest_s;
  // The rest ends when the wheels first move, in whichever form they are given.
  constexpr double kMovingMps = 1e-3;
  for (const WheelTicks& w : d.wheels) {
    if (w.t > t0 + window) break;
    if (w.left != d.wheels.front().left || w.right != d.wheels.front().right) {
      window = w.t - t0;
      break;
    }
  }
  for (const WheelSpeeds& w : d.wheel_speeds) {
    if (w.t > t0 + window) break;
    if (std::abs(w.left_mps) > kMovingMps || std::abs(w.right_mps) > kMovingMps) {
      window = w.t - t0;
      break;
    }
  }
  for (const TwistSample& s : d.body_twist) {
    if (s.t > t0 + window) break;
    if (std::abs(s.vx) > kMovingMps || std::abs(s.vyaw) > kMovingMps) {
      window = s.t - t0;
      break;
    }
  }
  if (window < kMinRest) {
    rep.imu_calibration_note = fmt::format("skipped: the wheels turned after only {:.2f} s of rest", window);
    return;
  }
  Eigen::Vector3d gs = Eigen::Vector3d::Zero(), as = Eigen::Vector3d::Zero();
  int ng = 0, na = 0;
  for (const ImuSample& s : imu) {
    if (s.t >= t0 + window) break;
    if (s.kind == ImuKind::kGyro) {
      gs += R_base_imu * s.v;
      ++ng;
    } else {
      as += R_base_imu * s.v;
      ++na;
    }
  }
  if (ng < 10 || na < 10) {
    rep.imu_calibration_note = fmt::format("skipped: only {} gyro and {} accel samples in {:.2f} s", ng, na, window);
    return;
  }
  rep.gyro_bias_base = gs / ng;
  // At rest on a level floor the accelerometer reads +g along base_link z.
  rep.accel_bias_base = as / na - Eigen::Vector3d(0.0, 0.0, kGravity);
  rep.imu_calibrated = true;
  rep.imu_calibration_note = fmt::format("from {} gyro and {} accel samples in the first {:.2f} s at rest", ng, na, window);
}

namespace {

/// The gyro's yaw rates in base_link, from `imu` in time order, whether or not the gyro is fused
/// (they are the same device's): the accelerometer's lever-arm term needs their slope.
std::vector<YawRateSample> base_yaw_rates(const std::vector<ImuSample>& imu, const Eigen::Matrix3d& R_base_imu) {
  std::vector<YawRateSample> out;
  for (const ImuSample& s : imu) {
    if (s.kind == ImuKind::kGyro) out.push_back({s.t, (R_base_imu * s.v).z()});
  }
  return out;
}

/// The IMU samples in time order (the gyro's and the accelerometer's streams merged). Each stream
/// is in order in a valid dataset, but a file may give one stream after the other.
std::vector<ImuSample> imu_in_time_order(const std::vector<ImuSample>& imu) {
  std::vector<ImuSample> out = imu;
  std::stable_sort(out.begin(), out.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  return out;
}

void add_imu(const Dataset& d, const FusionConfig& cfg, const Mounts& mounts, PreprocessReport& rep,
             std::vector<Measurement>& out) {
  const Eigen::Matrix3d R_base_imu = mounts.T_base_imu.linear();
  const std::vector<ImuSample> imu = imu_in_time_order(d.imu);
  calibrate_imu(d, imu, cfg, R_base_imu, rep);
  uint64_t gseq = 0, aseq = 0;
  const bool lever_term = cfg.imu.config[kRlAx] && cfg.imu.angular_acceleration_window_s > 0.0;
  const std::vector<YawRateSample> yaw_rates = lever_term ? base_yaw_rates(imu, R_base_imu) : std::vector<YawRateSample>{};
  for (const ImuSample& s : imu) {
    uint64_t& seq = s.kind == ImuKind::kGyro ? gseq : aseq;
    if (std::optional<Measurement> m = imu_measurement(s, cfg, mounts, rep, yaw_rates, seq)) {
      out.push_back(std::move(*m));
      ++seq;
    }
  }
}

/// True when `t` is one of the sorted chain-start stamps (vo.csv writes stamps to 1 us).
bool starts_chain(const std::vector<double>& starts, double t) {
  const auto it = std::lower_bound(starts.begin(), starts.end(), t - 5e-7);
  return it != starts.end() && *it <= t + 5e-7;
}

void add_visual_odometry(const Dataset& d, const FusionConfig& cfg, PreprocessReport& report,
                         std::vector<Measurement>& out) {
  const PoseSourceConfig& vo = cfg.visual_odometry;
  const Trajectory& tr = d.visual_odometry;
  uint64_t seq = 0;
  const int vars_abs[3] = {kRlX, kRlY, kRlYaw}, vars_diff[3] = {kRlVx, kRlVy, kRlVyaw};
  const double sig_abs[3] = {vo.position_noise_m, vo.position_noise_m, vo.yaw_noise_rad};
  const double sig_diff[3] = {vo.linear_noise_mps, vo.linear_noise_mps, vo.angular_noise_radps};
  const int* vars = vo.differential ? vars_diff : vars_abs;
  const double* sig = vo.differential ? sig_diff : sig_abs;
  int dim = 0;
  for (int j = 0; j < 3; ++j) dim += vo.config[vars[j]] ? 1 : 0;
  if (dim == 0) return;
  for (std::size_t k = vo.differential ? 1 : 0; k < tr.size(); ++k) {
    double values[3];
    double t = tr[k].t;
    if (vo.differential) {
      // A tracking loss between the two poses: the later one hangs off a dead-reckoned keyframe.
      if (starts_chain(d.visual_odometry_chain_starts, tr[k].t)) {
        ++report.vo_chain_breaks;
        continue;
      }
      // The relative motion between consecutive poses, in the earlier pose's frame, as a velocity.
      const double dt = tr[k].t - tr[k - 1].t;
      const Eigen::Isometry3d delta = tr[k - 1].T().inverse() * tr[k].T();
      values[0] = delta.translation().x() / dt;
      values[1] = delta.translation().y() / dt;
      values[2] = yaw_from_quat(Eigen::Quaterniond(delta.linear())) / dt;
      t = 0.5 * (tr[k - 1].t + tr[k].t);
    } else {
      values[0] = tr[k].p.x();
      values[1] = tr[k].p.y();
      values[2] = yaw_from_quat(tr[k].q);
    }
    Measurement m = make(t, tr[k].t, kSensorVo, seq++, MeasKind::kDirect, dim);
    int i = 0;
    for (int j = 0; j < 3; ++j) {
      if (!vo.config[vars[j]]) continue;
      m.z[i] = values[j];
      m.R(i, i) = sig[j] * sig[j];
      m.index[i] = PlanarState::from_rl(vars[j]);
      ++i;
    }
    out.push_back(m);
  }
}

}  // namespace

Measurement ips_fix_measurement(const IpsFix& f, const FusionConfig& cfg, const Mounts& mounts, uint64_t seq) {
  const double var = cfg.ips.noise_m * cfg.ips.noise_m;
  const double delay = (cfg.ips.delay_from_data ? f.time_since_emission_s : cfg.ips.delay_s) + cfg.ips.host_delay_s;
  Measurement m = make(f.t - delay, f.t, kSensorIps, seq, MeasKind::kIpsPosition, 2);
  m.z << f.p_hedge_in_map.x(), f.p_hedge_in_map.y();
  m.R.diagonal().setConstant(var);
  m.lever = mounts.p_hedge_in_base;
  m.loss = cfg.ips.robust_loss;
  m.loss_scale = cfg.ips.robust_scale;
  return m;
}

Measurement ips_heading_measurement(const IpsHeading& h, const FusionConfig& cfg, const Mounts& mounts, uint64_t seq) {
  const double var = cfg.ips_heading.noise_rad * cfg.ips_heading.noise_rad;
  const double delay = (cfg.ips.delay_from_data ? h.time_since_emission_s : cfg.ips.delay_s) + cfg.ips.host_delay_s;
  Measurement m = make(h.t - delay, h.t, kSensorIpsHeading, seq, MeasKind::kDirect, 1);
  m.z << wrap_angle(h.yaw_rad - mounts.paired_axis_yaw_in_base_rad);
  m.R(0, 0) = var;
  m.index[0] = PlanarState::kYaw;
  m.loss = cfg.ips_heading.robust_loss;
  m.loss_scale = cfg.ips_heading.robust_scale;
  return m;
}

void push_body_twist(const TwistSample& s, const FusionConfig& cfg, uint64_t seq, std::vector<Measurement>& out) {
  const Eigen::Matrix3d C = Eigen::Vector3d(s.vx_var, s.vy_var, s.vyaw_var).asDiagonal();
  const std::size_t n = out.size();
  push_wheel_twist(cfg, s.t, seq, Eigen::Vector3d(s.vx, s.vy, s.vyaw), C, out);
  for (std::size_t i = n; i < out.size(); ++i) {
    out[i].loss = cfg.wheels.robust_loss;
    out[i].loss_scale = cfg.wheels.robust_scale;
  }
}

std::optional<Measurement> imu_measurement(const ImuSample& s, const FusionConfig& cfg, const Mounts& mounts,
                                           const PreprocessReport& rep, const std::vector<YawRateSample>& yaw_rates,
                                           uint64_t seq) {
  const Eigen::Matrix3d R_base_imu = mounts.T_base_imu.linear();
  if (s.kind == ImuKind::kGyro && cfg.imu.config[kRlVyaw]) {
    const Eigen::Vector3d w = R_base_imu * s.v - rep.gyro_bias_base;
    Measurement m = make(s.t, s.t, kSensorGyro, seq, MeasKind::kGyroZ, 1);
    m.z << w.z();
    m.R(0, 0) = cfg.imu.gyro_noise_radps * cfg.imu.gyro_noise_radps;
    m.loss = cfg.imu.robust_loss;
    m.loss_scale = cfg.imu.robust_scale;
    return m;
  }
  if (s.kind != ImuKind::kAccel || !cfg.imu.config[kRlAx]) return std::nullopt;
  Eigen::Vector3d f = R_base_imu * s.v - rep.accel_bias_base;
  // Planar robot on a level floor: gravity lies along base_link z only, so x and y are the
  // linear acceleration whether or not it is removed.
  if (cfg.imu.remove_gravitational_acceleration) f.z() -= kGravity;
  // Take off the yaw acceleration's lever-arm term alpha x r, which the model does not predict.
  const Eigen::Vector3d r = mounts.T_base_imu.translation();
  const double alpha = yaw_acceleration(yaw_rates, s.t, cfg.imu.angular_acceleration_window_s);
  f.x() += alpha * r.y();
  f.y() -= alpha * r.x();
  Measurement m = make(s.t, s.t, kSensorAccel, seq, MeasKind::kAccelXY, 2);
  m.z << f.x(), f.y();
  m.R.diagonal().setConstant(cfg.imu.accel_noise_mps2 * cfg.imu.accel_noise_mps2);
  m.lever = r;
  m.loss = cfg.imu.robust_loss;
  m.loss_scale = cfg.imu.robust_scale;
  return m;
}

Mounts resolve_mounts(const FusionConfig& cfg, const Calibration& c, std::vector<std::string>* notes) {
  Mounts m;
  m.p_hedge_in_base = cfg.ips.T_base_sensor ? Eigen::Vector3d(cfg.ips.T_base_sensor->translation()) : c.p_hedge_in_base;
  m.T_base_imu = cfg.imu.T_base_sensor ? *cfg.imu.T_base_sensor : c.T_base_imu;
  m.paired_axis_yaw_in_base_rad = cfg.ips_heading.T_base_sensor
                                      ? rpy_from_quat(Eigen::Quaterniond(cfg.ips_heading.T_base_sensor->linear())).z()
                                      : c.paired_axis_yaw_in_base_rad;
  if (notes) {
    auto from = [](bool config) { return config ? "the config's T_base_sensor" : "calibration.yaml"; };
    const Eigen::Vector3d& p = m.p_hedge_in_base;
    notes->push_back(fmt::format("ips lever arm [{:.3f}, {:.3f}, {:.3f}] m from {}", p.x(), p.y(), p.z(),
                                 from(cfg.ips.T_base_sensor.has_value())));
    const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(m.T_base_imu.linear()));
    const Eigen::Vector3d t = m.T_base_imu.translation();
    notes->push_back(fmt::format("imu T_base_imu xyz [{:.3f}, {:.3f}, {:.3f}] m rpy [{:.4f}, {:.4f}, {:.4f}] rad from {}", t.x(),
                                 t.y(), t.z(), rpy.x(), rpy.y(), rpy.z(), from(cfg.imu.T_base_sensor.has_value())));
    notes->push_back(fmt::format("paired-beacon axis yaw {:.4f} rad from {}", m.paired_axis_yaw_in_base_rad,
                                 from(cfg.ips_heading.T_base_sensor.has_value())));
  }
  return m;
}

namespace {
/// Each sensor's robust loss (SensorCommon::robust_loss) onto its measurements.
void set_robust_losses(const FusionConfig& cfg, std::vector<Measurement>& out) {
  const SensorCommon* by_sensor[kSensorCount] = {&cfg.ips, &cfg.wheels, &cfg.imu, &cfg.imu, &cfg.visual_odometry,
                                                 &cfg.ips_heading};
  for (Measurement& m : out) {
    const SensorCommon& s = *by_sensor[m.sensor];
    m.loss = s.robust_loss;
    m.loss_scale = s.robust_scale;
  }
}
}  // namespace

std::vector<TwistSample> wheel_twists(const Dataset& d, const FusionConfig& cfg) {
  std::vector<Measurement> ms;
  PreprocessReport rep;
  if (cfg.wheels.input == "speeds") add_wheel_speeds(d, cfg, ms);
  else if (cfg.wheels.input == "twist") add_body_twist(d, cfg, ms);
  else add_wheels(d, cfg, rep, ms);
  std::vector<TwistSample> out;
  out.reserve(ms.size());
  for (const Measurement& m : ms) {
    TwistSample s;
    s.t = m.t;
    s.vx_var = cfg.wheels.vx_noise_mps * cfg.wheels.vx_noise_mps;
    s.vy_var = cfg.wheels.vy_noise_mps * cfg.wheels.vy_noise_mps;
    s.vyaw_var = cfg.wheels.vyaw_noise_radps * cfg.wheels.vyaw_noise_radps;
    for (int i = 0; i < static_cast<int>(m.z.size()); ++i) {
      const int k = m.index[i];
      const double v = m.z[i], var = m.R(i, i);
      if (k == PlanarState::kVx) s.vx = v, s.vx_var = var;
      if (k == PlanarState::kVy) s.vy = v, s.vy_var = var;
      if (k == PlanarState::kVyaw) s.vyaw = v, s.vyaw_var = var;
    }
    out.push_back(s);
  }
  return out;
}

std::vector<Measurement> make_measurements(const Dataset& d, const FusionConfig& cfg, PreprocessReport& report) {
  const Mounts mounts = resolve_mounts(cfg, d.calibration, &report.mounts);
  std::vector<Measurement> out;
  out.reserve(d.ips.size() + d.ips_ranges.size() + d.wheels.size() + d.imu.size());
  if (cfg.ips.enabled && cfg.ips.config[kRlX]) {
    if (cfg.ips.mode == "ranges") add_ranges(d, cfg, mounts, report, out);
    else add_ips(d, cfg, mounts, report, out);
  }
  if (cfg.ips_heading.enabled) add_ips_heading(d, cfg, mounts, out);
  if (cfg.wheels.enabled) {
    if (cfg.wheels.input == "speeds") add_wheel_speeds(d, cfg, out);
    else if (cfg.wheels.input == "twist") add_body_twist(d, cfg, out);
    else add_wheels(d, cfg, report, out);
  }
  if (cfg.imu.enabled) add_imu(d, cfg, mounts, report, out);
  if (cfg.visual_odometry.enabled) add_visual_odometry(d, cfg, report, out);
  set_robust_losses(cfg, out);
  std::stable_sort(out.begin(), out.end(), [](const Measurement& a, const Measurement& b) {
    if (a.t_arrival != b.t_arrival) return a.t_arrival < b.t_arrival;
    return process_before(a, b);
  });
  return out;
}

}  // namespace fusionmap::fusion
