#include "fusion/planar_stream.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/process_noise.hpp"

namespace fusionmap::fusion {

namespace {

using Engine = FusionEngine<PlanarMotionModel>;
using S = PlanarState;

double sensor_timeout(const FusionConfig& cfg, int s) {
  switch (s) {
    case kSensorIps: return cfg.ips.timeout_s;
    case kSensorWheels: return cfg.wheels.timeout_s;
    case kSensorVo: return cfg.visual_odometry.timeout_s;
    case kSensorIpsHeading: return cfg.ips_heading.timeout_s;
    default: return cfg.imu.timeout_s;
  }
}

/// Whether sensor s counts for the timeout flags. The paired-beacon heading is optional hardware:
/// it counts once it has delivered anything.
bool sensor_used(const FusionConfig& cfg, int s, const SensorStats& st) {
  switch (s) {
    case kSensorIps: return cfg.ips.enabled && cfg.ips.config[kRlX];
    case kSensorWheels: return cfg.wheels.enabled;
    case kSensorGyro: return cfg.imu.enabled && cfg.imu.config[kRlVyaw];
    case kSensorVo: return cfg.visual_odometry.enabled;
    case kSensorIpsHeading: return cfg.ips_heading.enabled && st.accepted + st.rejected_gate + st.rejected_other > 0;
    default: return cfg.imu.enabled && cfg.imu.config[kRlAx];
  }
}

FusedSample sample(const Engine& e, const FusionConfig& cfg, double t) {
  FusedSample s;
  s.t = t;
  e.estimate_at(t, s.x, s.P);
  bool any_recent = false;
  for (int k = 0; k < kSensorCount; ++k) {
    const SensorStats& st = e.stats()[k];
    s.accepted.push_back(st.accepted);
    s.rejected.push_back(st.rejected_gate + st.rejected_other);
    if (!sensor_used(cfg, k, st)) continue;
    if (t - st.last_time > sensor_timeout(cfg, k)) s.timed_out |= 1u << k;
    if (t - st.last_time <= cfg.sensor_timeout) any_recent = true;
  }
  if (!any_recent) s.timed_out |= 1u << kSensorCount;
  return s;
}

/// Whether the measurements hold any IPS fix or range: without one (no IPS in the sensor set),
/// the filter starts from initial_state and dead-reckons.
bool has_ips(const std::vector<Measurement>& ms) {
  for (const Measurement& m : ms)
    if (m.sensor == kSensorIps) return true;
  return false;
}

RangeWindowOptions range_window(const FusionConfig& cfg) {
  RangeWindowOptions o;
  o.window_s = cfg.ips.start_window_s;
  o.range_noise_m = cfg.ips.range_noise_m;
  return o;
}

/// Where the IPS puts the robot from ms[from] on: fixes, or a window of ranges (fusion/start_fix.hpp).
IpsLocation locate(const std::vector<Measurement>& ms, std::size_t from, const FusionConfig& cfg) {
  IpsLocation loc = locate_from_fixes(ms, from, cfg.ips.noise_m, kSensorIps);
  if (!loc.found && cfg.ips.mode == "ranges") loc = locate_from_ranges(ms, from, range_window(cfg), kSensorIps, kSensorWheels);
  return loc;
}

std::string no_location_message(const FusionConfig& cfg) {
  return cfg.ips.mode == "ranges"
             ? fmt::format("fusion: initialize_from_ips is set but no {:.1f} s window of ranges holds {} ranges "
                           "to 3 or more anchors (nor is there an IPS fix)",
                           range_window(cfg).max_window_s, range_window(cfg).min_ranges)
             : std::string("fusion: initialize_from_ips is set but the dataset has no valid IPS fix");
}

struct FilterStart {
  PlanarVec x0;
  PlanarMat P0 = PlanarMat::Zero();
  PlanarMat Q = PlanarMat::Zero();
};

/// The filter's initial state and covariance for a start heading yaw0 (x, y from `loc` when it
/// was found), and its process noise.
FilterStart filter_start(const FusionConfig& cfg, double yaw0, const IpsLocation& loc) {
  FilterStart st;
  for (int i = 0; i < S::kDim; ++i) st.x0[i] = cfg.initial_state[i];
  st.x0[S::kYaw] = yaw0;
  const Eigen::Vector2d lever_xy = loc.lever.head<2>();
  if (loc.found) {
    const Eigen::Vector2d lever = rotate2(yaw0, lever_xy);
    st.x0[S::kX] = loc.p_hedge.x() - lever.x();
    st.x0[S::kY] = loc.p_hedge.y() - lever.y();
  }
  PlanarMat& P0 = st.P0;
  PlanarMat& Q = st.Q;
  for (int i = 0; i < S::kDim; ++i) {
    P0(i, i) = cfg.initial_estimate_covariance[i];
    Q(i, i) = cfg.process_noise_covariance[i];
  }
  if (loc.found) {
    // x, y come from the median of the first fixes (or a window of ranges): their variance is
    // that location's, not the configured prior (with a 1 m^2 prior, a multipath fix right after
    // the start would be taken).
    const double var = loc.variance_m2;
    P0(S::kX, S::kX) = std::min(P0(S::kX, S::kX), var);
    P0(S::kY, S::kY) = std::min(P0(S::kY, S::kY), var);
    // x, y = p_hedge - R(yaw0) lever, so they carry the yaw uncertainty through the lever arm:
    // the fixes pin the mobile beacon, not base_link. Without this correlation, fixes at rest
    // would "observe" yaw against an x, y prior that was itself derived from them.
    const Eigen::Vector2d J = rotate2(yaw0 + kPi / 2, lever_xy);  // d(R(yaw) lever)/dyaw.
    const double var_yaw = P0(S::kYaw, S::kYaw);
    P0.block<2, 2>(S::kX, S::kX) += J * J.transpose() * var_yaw;
    P0.block<2, 1>(S::kX, S::kYaw) = -J * var_yaw;
    P0.block<1, 2>(S::kYaw, S::kX) = -J.transpose() * var_yaw;
  }
  if (!cfg.estimate_gyro_bias) {  // Freeze the bias state at its initial value.
    P0(S::kGyroBias, S::kGyroBias) = 1e-12;
    Q(S::kGyroBias, S::kGyroBias) = 0.0;
  }
  if (!cfg.estimate_wheel_slip) {  // Freeze the slip coefficient at its initial value.
    P0(S::kWheelSlip, S::kWheelSlip) = 1e-12;
    Q(S::kWheelSlip, S::kWheelSlip) = 0.0;
  }
  return st;
}

EngineOptions engine_options(const FusionConfig& cfg, const RunOptions& opt) {
  EngineOptions eo;
  eo.history_length_s = cfg.history_length;
  eo.max_time_jump_s = cfg.max_time_jump;
  eo.sensor_names = kPlanarSensorNames;
  eo.rejection_threshold = {cfg.ips.rejection_threshold, cfg.wheels.rejection_threshold, cfg.imu.rejection_threshold,
                            cfg.imu.rejection_threshold, cfg.visual_odometry.rejection_threshold,
                            cfg.ips_heading.rejection_threshold};
  eo.max_consecutive_rejections = {cfg.ips.max_consecutive_rejections, cfg.wheels.max_consecutive_rejections,
                                   cfg.imu.max_consecutive_rejections, cfg.imu.max_consecutive_rejections,
                                   cfg.visual_odometry.max_consecutive_rejections, cfg.ips_heading.max_consecutive_rejections};
  // A forced IPS fix re-localises: x and y get a room-scale variance of 1 m^2 first.
  eo.reset_on_force = {{{S::kX, 1.0}, {S::kY, 1.0}}, {}, {}, {}, {}, {}};
  eo.range_mixture = cfg.ips.mixture;
  eo.range_scale = cfg.ips.online_scale;
  eo.range_noise_m = cfg.ips.range_noise_m;
  eo.record_for_smoother = opt.smooth || opt.relative_motion;
  eo.record_decisions = opt.keep_decisions;
  return eo;
}

/// The reset that puts the filter at `loc` at time t (its heading `yaw` kept, with its prior's
/// variance at least) and restarts its velocities from rest with room for any speed the robot
/// really has.
Measurement reset_measurement(double t, double yaw, double var_yaw, const IpsLocation& loc, const FusionConfig& cfg) {
  const Eigen::Vector2d lever = rotate2(yaw, loc.lever.head<2>());
  Measurement m;
  m.t = m.t_arrival = t;
  m.sensor = kSensorIps;
  m.channel = -1;
  m.kind = MeasKind::kReset;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::array<std::pair<int, double>, 6> values{{{S::kX, loc.p_hedge.x() - lever.x()},
                                                      {S::kY, loc.p_hedge.y() - lever.y()},
                                                      {S::kYaw, nan},
                                                      {S::kVx, 0.0},
                                                      {S::kVy, 0.0},
                                                      {S::kVyaw, 0.0}}};
  const std::array<double, 6> var{loc.variance_m2, loc.variance_m2,
                                  std::max(var_yaw, cfg.initial_estimate_covariance[S::kYaw]), 1.0, 1.0, 4.0};
  m.z.resize(6);
  m.R = MeasMat::Zero(6, 6);
  for (int j = 0; j < 6; ++j) {
    m.index[j] = values[j].first;
    m.z[j] = values[j].second;
    m.R(j, j) = var[j];
  }
  return m;
}

/// Without a gyro, the yaw rate's process noise raised to what the wheels need (fusion/process_noise.hpp).
std::string derive_process_noise(const std::vector<Measurement>& ms, FusionConfig& cfg) {
  if (!cfg.wheels.derive_yaw_rate_noise || !cfg.wheels.enabled || !cfg.wheels.config[kRlVyaw]) return {};
  if (std::any_of(ms.begin(), ms.end(), [](const Measurement& m) { return m.sensor == kSensorGyro; })) return {};
  const double q = yaw_rate_noise_from_wheels(ms, kSensorWheels);
  double& configured = cfg.process_noise_covariance[S::kVyaw];
  std::string note;
  if (q > configured) {
    note = fmt::format("no gyro: the yaw rate's process noise raised from {:.3g} to {:.3g} rad^2/s^3 (the wheels' yaw-rate changes)",
                       configured, q);
    configured = q;
  } else {
    note = fmt::format("no gyro: the yaw rate's process noise {:.3g} rad^2/s^3 covers the wheels' yaw-rate changes ({:.3g})",
                       configured, q);
  }
  return note;
}

double clock_of(const Measurement& m, const RunOptions& opt) { return opt.arrival_order ? m.t_arrival : m.t; }

}  // namespace

PlanarStream::PlanarStream(const FusionConfig& cfg, const RunOptions& opt, bool absolute_position, std::size_t reserve)
    : cfg_(cfg),
      opt_(opt),
      absolute_(absolute_position),
      reserve_(reserve),
      monitor_(cfg.health, kSensorIps, absolute_position),
      period_(cfg.frequency > 0 ? 1.0 / cfg.frequency : 0.0) {}

std::vector<FusedSample> PlanarStream::take_outputs() {
  std::vector<FusedSample> out;
  out.swap(out_);
  return out;
}

std::vector<std::string> PlanarStream::take_notices() {
  std::vector<std::string> out;
  out.swap(notices_);
  return out;
}

void PlanarStream::push(const Measurement& m) {
  ++pushed_;
  if (started()) {
    process(m);
    return;
  }
  held_.push_back(m);
  if (try_start(false)) {
    std::vector<Measurement> held;
    held.swap(held_);
    for (const Measurement& h : held) process(h);
  }
}

void PlanarStream::finish() {
  if (!started()) {
    if (held_.empty()) throw Error("fusion: the dataset gives no measurement to fuse (every sensor empty or disabled)");
    if (!try_start(true)) throw Error(no_location_message(cfg_));
    std::vector<Measurement> held;
    held.swap(held_);
    for (const Measurement& h : held) process(h);
  }
  while (period_ > 0 && static_cast<double>(k_out_) * period_ <= t_last_) {
    output(static_cast<double>(k_out_) * period_);
    ++k_out_;
  }
}

bool PlanarStream::try_start(bool at_end) {
  // Offline the whole run is known: the start reads all of it, as it always has.
  const std::vector<Measurement>& window = all_ ? *all_ : held_;
  const bool from_ips = cfg_.initialize_from_ips && (all_ ? has_ips(window) : absolute_);
  if (from_ips) {
    const IpsLocation loc = locate(window, 0, cfg_);
    if (!all_ && !at_end && !loc.complete) return false;
    if (!loc.found) {
      if (!at_end && !all_ && !has_ips(window)) return false;  // No IPS measurement yet.
      throw Error(no_location_message(cfg_));
    }
    start_from(window, loc.t, loc);
    return true;
  }
  double t_min = 1e300, c_min = 1e300, c_max = -1e300;
  for (const Measurement& m : window) {
    t_min = std::min(t_min, m.t);
    c_min = std::min(c_min, clock_of(m, opt_));
    c_max = std::max(c_max, clock_of(m, opt_));
  }
  if (!all_ && !at_end && c_max - c_min < cfg_.history_length) return false;
  start_from(window, t_min, IpsLocation{});
  return true;
}

void PlanarStream::start_from(const std::vector<Measurement>& window, double t0, const IpsLocation& loc) {
  const std::string noise_note = derive_process_noise(window, cfg_);
  // The hypotheses are told apart by the IPS fixes: without an IPS there is nothing to choose by.
  const int n = (all_ ? has_ips(window) : absolute_) ? cfg_.heading_hypotheses : 1;
  std::vector<Engine> engines;
  engines.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double yaw0 = wrap_angle(cfg_.initial_state[S::kYaw] + 2.0 * kPi * k / n);
    const FilterStart st = filter_start(cfg_, yaw0, loc);
    engines.emplace_back(engine_options(cfg_, opt_));
    engines.back().initialize(st.x0, st.P0, st.Q, t0);
    if (reserve_ > 0 && (opt_.smooth || opt_.relative_motion)) engines.back().reserve_records(reserve_);
  }
  hyp_ = std::make_unique<HeadingHypotheses>(std::move(engines), kSensorIps);
  t0_ = t0;
  t_last_ = t0;
  // Outputs fall on whole multiples of the period (0.1 s at 10 Hz), the first at or after t0.
  k_out_ = period_ > 0 ? static_cast<long>(std::ceil(t0 / period_ - 1e-9)) : 0;
  start_ = loc.found ? fmt::format("started at t = {:.3f} s from {}", t0, loc.how)
                     : fmt::format("started at t = {:.3f} s from initial_state", t0);
  notices_.push_back(start_);
  if (!noise_note.empty()) {
    process_noise_note_ = noise_note;
    notices_.push_back(noise_note);
  }
}

void PlanarStream::output(double t) {
  out_.push_back(sample(hyp_->best(), cfg_, t));
  FusedSample& f = out_.back();
  f.hypothesis = hyp_->best_index();
  // The row itself must pass the state checks too: it is predicted from the last measurement.
  std::string detail;
  const HealthIssue row = monitor_.state_issue<PlanarState>(f.x, f.P, detail);
  if (monitor_.healthy() && row != HealthIssue::kNone) {
    health_.events.push_back({t, row, "the output predicted to this time: " + detail, false});
  }
  f.healthy = monitor_.healthy() && row == HealthIssue::kNone;
  if (!f.healthy) ++health_.unhealthy_outputs;
}

void PlanarStream::process(const Measurement& m) {
  if (m.t < t0_) {
    ++before_init_;
    return;
  }
  const double clock = clock_of(m, opt_);
  while (period_ > 0 && static_cast<double>(k_out_) * period_ < clock) {
    output(static_cast<double>(k_out_) * period_);
    ++k_out_;
  }
  const CorrectResult r = hyp_->push(m);
  ++measurements_;
  t_last_ = std::max(t_last_, clock);
  if (pending_reset_) since_failure_.push_back(m);
  const Engine& e = hyp_->best();
  if (const HealthIssue issue = monitor_.update<PlanarState>(m.sensor, r, e.ekf().x(), e.ekf().P());
      issue != HealthIssue::kNone) {
    on_failure(issue);
  }
  if (pending_reset_) try_pending_reset();
  if (period_ == 0) output(hyp_->best().time());
}

/// A health failure: recorded, and (when configured) answered with a reset that re-localises the
/// filter at its current time from the next absolute measurements.
void PlanarStream::on_failure(HealthIssue issue) {
  const Engine& e = hyp_->best();
  HealthEvent ev{e.time(), issue, monitor_.detail(), false};
  notices_.push_back(fmt::format("unhealthy at t = {:.3f} s: {}", ev.t, ev.detail));
  monitor_.restart();
  const bool may_reset = cfg_.health.reset && health_.resets_scheduled < cfg_.health.max_resets && !pending_reset_;
  if (may_reset && all_) {
    const IpsLocation loc = locate(*all_, pushed_, cfg_);
    if (loc.found) {
      hyp_->push(reset_measurement(e.time(), e.ekf().x()[S::kYaw], e.ekf().P()(S::kYaw, S::kYaw), loc, cfg_));
      ++health_.resets_scheduled;
      ev.reset = true;
      ev.detail += fmt::format("; re-localised from {}", loc.how);
    }
  } else if (may_reset) {
    pending_reset_ = true;
    pending_event_ = health_.events.size();
    pending_t_ = e.time();
    pending_yaw_ = e.ekf().x()[S::kYaw];
    pending_var_yaw_ = e.ekf().P()(S::kYaw, S::kYaw);
    since_failure_.clear();
  }
  health_.events.push_back(std::move(ev));
}

void PlanarStream::try_pending_reset() {
  const IpsLocation loc = locate(since_failure_, 0, cfg_);
  if (!loc.complete) return;
  pending_reset_ = false;
  since_failure_.clear();
  if (!loc.found) return;
  const Measurement m = reset_measurement(pending_t_, pending_yaw_, pending_var_yaw_, loc, cfg_);
  hyp_->push(m);
  ++health_.resets_scheduled;
  HealthEvent& ev = health_.events[pending_event_];
  ev.reset = true;
  ev.detail += fmt::format("; re-localised from {}", loc.how);
  notices_.push_back(fmt::format("reset at t = {:.3f} s: re-localised from {}", m.t, loc.how));
}

}  // namespace fusionmap::fusion
