#include "fusion/runner.hpp"

#include "fusion/relative_motion.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "core/multilateration.hpp"
#include "fusion/health.hpp"
#include "fusion/heading_hypotheses.hpp"
#include "fusion/relative_motion.hpp"
#include "fusion/process_noise.hpp"
#include "fusion/smoother.hpp"
#include "fusion/start_fix.hpp"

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

/// The initial state: configured values, with x, y from the IPS when asked (and the IPS is in
/// use; returns whether it was). `loc` gets the location used.
bool initial_state(const std::vector<Measurement>& ms, const FusionConfig& cfg, double yaw0, PlanarVec& x0,
                   double& t0, IpsLocation& loc) {
  for (int i = 0; i < S::kDim; ++i) x0[i] = cfg.initial_state[i];
  x0[S::kYaw] = yaw0;
  t0 = 1e300;
  for (const Measurement& m : ms) t0 = std::min(t0, m.t);
  if (!cfg.initialize_from_ips || !has_ips(ms)) return false;
  loc = locate(ms, 0, cfg);
  if (!loc.found) {
    throw Error(cfg.ips.mode == "ranges"
                    ? fmt::format("fusion: initialize_from_ips is set but no {:.1f} s window of ranges holds {} ranges "
                                  "to 3 or more anchors (nor is there an IPS fix)",
                                  range_window(cfg).max_window_s, range_window(cfg).min_ranges)
                    : std::string("fusion: initialize_from_ips is set but the dataset has no valid IPS fix"));
  }
  t0 = loc.t;
  const Eigen::Vector2d lever = rotate2(x0[S::kYaw], loc.lever.head<2>());
  x0[S::kX] = loc.p_hedge.x() - lever.x();
  x0[S::kY] = loc.p_hedge.y() - lever.y();
  return true;
}

struct FilterStart {
  PlanarVec x0;
  PlanarMat P0 = PlanarMat::Zero();
  PlanarMat Q = PlanarMat::Zero();
  double t0 = 0.0;
  IpsLocation location;  ///< Where the IPS put the robot, when it started from it.
};

/// The filter's initial state and covariance for a start heading yaw0, and its process noise.
FilterStart filter_start(const std::vector<Measurement>& ms, const FusionConfig& cfg, double yaw0) {
  FilterStart st;
  const bool from_ips = initial_state(ms, cfg, yaw0, st.x0, st.t0, st.location);
  const Eigen::Vector2d lever_xy = st.location.lever.head<2>();
  PlanarMat& P0 = st.P0;
  PlanarMat& Q = st.Q;
  for (int i = 0; i < S::kDim; ++i) {
    P0(i, i) = cfg.initial_estimate_covariance[i];
    Q(i, i) = cfg.process_noise_covariance[i];
  }
  if (from_ips) {
    // x, y come from the median of the first fixes (or a window of ranges): their variance is
    // that location's, not the configured prior (with a 1 m^2 prior, a multipath fix right after
    // the start would be taken).
    const double var = st.location.variance_m2;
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
  eo.range_noise_m = cfg.ips.range_noise_m;
  eo.record_for_smoother = opt.smooth || opt.relative_motion;
  eo.record_decisions = opt.keep_decisions;
  return eo;
}

/// One engine per heading hypothesis: the configured start heading and the others spread evenly
/// round the circle from it (fusion/heading_hypotheses.hpp).
HeadingHypotheses start_engines(const std::vector<Measurement>& ms, const FusionConfig& cfg, const RunOptions& opt,
                                double& t0, IpsLocation& location) {
  // The hypotheses are told apart by the IPS fixes: without an IPS there is nothing to choose by.
  const int n = has_ips(ms) ? cfg.heading_hypotheses : 1;
  std::vector<Engine> engines;
  engines.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double yaw0 = wrap_angle(cfg.initial_state[S::kYaw] + 2.0 * kPi * k / n);
    const FilterStart st = filter_start(ms, cfg, yaw0);
    engines.emplace_back(engine_options(cfg, opt));
    engines.back().initialize(st.x0, st.P0, st.Q, st.t0);
    if (opt.smooth || opt.relative_motion) engines.back().reserve_records(ms.size());  // At most one predict step per measurement.
    t0 = st.t0;
    location = st.location;
  }
  return HeadingHypotheses(std::move(engines), kSensorIps);
}

/// Sets each sample's relative-motion covariance from `cross` (entry k: Cov(e_k-1, e_k)) and the
/// covariances it goes with: `P_at` (the filter's at the states the cross-covariances were
/// carried between), or the samples' own. Only samples that `winner`, the final filter, gave
/// with the one before them get one: the others' states are another hypothesis's.
void attach_relative(std::vector<FusedSample>& samples, const std::vector<PlanarMat>& cross,
                     const std::vector<PlanarMat>* P_at, int winner) {
  for (std::size_t k = 1; k < samples.size() && k < cross.size(); ++k) {
    const FusedSample& a = samples[k - 1];
    FusedSample& b = samples[k];
    b.has_relative = a.hypothesis == winner && b.hypothesis == winner;
    if (!b.has_relative) continue;
    const PlanarMat& Pa = P_at ? (*P_at)[k - 1] : a.P;
    const PlanarMat& Pb = P_at ? (*P_at)[k] : b.P;
    b.rel_cov = relative_pose_covariance(a.x.head<3>(), b.x.head<3>(), Pa.topLeftCorner<3, 3>(),
                                         Pb.topLeftCorner<3, 3>(), cross[k].topLeftCorner<3, 3>());
  }
}

/// The reset that puts the filter at `loc` (its heading kept, with its prior's variance at least)
/// and restarts its velocities from rest with room for any speed the robot really has.
Measurement reset_measurement(const Engine& e, const IpsLocation& loc, const FusionConfig& cfg) {
  const PlanarVec& x = e.ekf().x();
  const PlanarMat& P = e.ekf().P();
  const Eigen::Vector2d lever = rotate2(x[S::kYaw], loc.lever.head<2>());
  Measurement m;
  m.t = m.t_arrival = e.time();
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
                                  std::max(P(S::kYaw, S::kYaw), cfg.initial_estimate_covariance[S::kYaw]), 1.0, 1.0, 4.0};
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
void derive_process_noise(const std::vector<Measurement>& ms, FusionConfig& cfg, FusionRun& run) {
  if (!cfg.wheels.derive_yaw_rate_noise || !cfg.wheels.enabled || !cfg.wheels.config[kRlVyaw]) return;
  if (std::any_of(ms.begin(), ms.end(), [](const Measurement& m) { return m.sensor == kSensorGyro; })) return;
  const double q = yaw_rate_noise_from_wheels(ms, kSensorWheels);
  double& configured = cfg.process_noise_covariance[S::kVyaw];
  if (q > configured) {
    run.process_noise_note = fmt::format(
        "no gyro: the yaw rate's process noise raised from {:.3g} to {:.3g} rad^2/s^3 (the wheels' yaw-rate changes)",
        configured, q);
    configured = q;
  } else {
    run.process_noise_note = fmt::format(
        "no gyro: the yaw rate's process noise {:.3g} rad^2/s^3 covers the wheels' yaw-rate changes ({:.3g})", configured, q);
  }
}

/// A health failure: recorded, and (when configured, and the IPS has more to say) answered with a
/// reset that re-localises the filter at its current time from the next absolute measurements.
void handle_failure(const std::vector<Measurement>& ms, std::size_t next, const FusionConfig& cfg, HealthIssue issue,
                    HealthMonitor& monitor, HeadingHypotheses& hyp, HealthReport& report) {
  const Engine& e = hyp.best();
  HealthEvent ev{e.time(), issue, monitor.detail(), false};
  if (cfg.health.reset && report.resets_scheduled < cfg.health.max_resets) {
    const IpsLocation loc = locate(ms, next, cfg);
    if (loc.found) {
      hyp.push(reset_measurement(e, loc, cfg));
      ++report.resets_scheduled;
      ev.reset = true;
      ev.detail += fmt::format("; re-localised from {}", loc.how);
    }
  }
  monitor.restart();
  report.events.push_back(std::move(ev));
}

}  // namespace

FusionRun run_fusion(const Dataset& d, const FusionConfig& given, const RunOptions& opt) {
  // finalize() fills what was left empty and checks every value; on a finalised config it changes
  // nothing. Taking a config straight from default_fusion_config() used to index an empty state.
  FusionConfig cfg = given;
  cfg.finalize();
  FusionRun run;
  std::vector<Measurement> ms = make_measurements(d, cfg, run.preprocess);
  if (ms.empty()) throw Error("fusion: the dataset gives no measurement to fuse (every sensor empty or disabled)");
  if (!opt.arrival_order) std::stable_sort(ms.begin(), ms.end(), process_before);
  run.sensors = sensor_set(cfg, d);
  if (cfg.initialize_from_ips && run.sensors.absolute_position() && !has_ips(ms)) {
    throw Error("fusion: initialize_from_ips is set but the dataset has no valid IPS fix or range");
  }

  derive_process_noise(ms, cfg, run);
  double t0 = 0.0;
  IpsLocation start;
  HeadingHypotheses hyp = start_engines(ms, cfg, opt, t0, start);
  run.t_init = t0;
  run.start = start.found ? fmt::format("started at t = {:.3f} s from {}", t0, start.how)
                          : fmt::format("started at t = {:.3f} s from initial_state", t0);
  HealthMonitor monitor(cfg.health, kSensorIps, run.sensors.absolute_position());

  const auto wall0 = std::chrono::steady_clock::now();
  const double period = cfg.frequency > 0 ? 1.0 / cfg.frequency : 0.0;
  // Outputs fall on whole multiples of the period (0.1 s at 10 Hz), the first at or after t0.
  long k_out = period > 0 ? static_cast<long>(std::ceil(t0 / period - 1e-9)) : 0;
  auto next_out = [&] { return static_cast<double>(k_out) * period; };
  double t_last = t0;
  auto output = [&](double t) {
    run.filtered.push_back(sample(hyp.best(), cfg, t));
    run.filtered.back().hypothesis = hyp.best_index();
    // The row itself must pass the state checks too: it is predicted from the last measurement.
    std::string detail;
    FusedSample& f = run.filtered.back();
    const HealthIssue row = monitor.state_issue<PlanarState>(f.x, f.P, detail);
    if (monitor.healthy() && row != HealthIssue::kNone) {
      run.health.events.push_back({t, row, "the output predicted to this time: " + detail, false});
    }
    f.healthy = monitor.healthy() && row == HealthIssue::kNone;
    if (!f.healthy) ++run.health.unhealthy_outputs;
  };
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const Measurement& m = ms[i];
    if (m.t < t0) {
      ++run.before_init;
      continue;
    }
    const double clock = opt.arrival_order ? m.t_arrival : m.t;
    while (period > 0 && next_out() < clock) {
      output(next_out());
      ++k_out;
    }
    const CorrectResult r = hyp.push(m);
    ++run.measurements;
    t_last = std::max(t_last, clock);
    const Engine& e = hyp.best();
    if (const HealthIssue issue = monitor.update<PlanarState>(m.sensor, r, e.ekf().x(), e.ekf().P());
        issue != HealthIssue::kNone) {
      handle_failure(ms, i + 1, cfg, issue, monitor, hyp, run.health);
    }
    if (period == 0) output(hyp.best().time());
  }
  while (period > 0 && next_out() <= t_last) {
    output(next_out());
    ++k_out;
  }
  run.health.resets = hyp.best().resets();
  if (const RangeMixture* mx = hyp.best().range_mixture()) {
    const auto& a = mx->component(0);
    const auto& b = mx->component(1);
    run.range_mixture = fmt::format(
        "range error mixture after {} refits: line of sight {:.0f}% mean {:+.3f} m std {:.3f} m; non-line-of-sight "
        "{:.0f}% mean {:+.3f} m std {:.3f} m",
        mx->refits(), 100 * a.weight, a.mean, std::sqrt(a.var), 100 * b.weight, b.mean, std::sqrt(b.var));
  }
  const Engine& engine = hyp.best();
  run.heading_hypotheses_left = hyp.alive();
  run.heading_decided_at = hyp.decided_at();
  run.heading_hypothesis = hyp.best_index();
  run.stats = engine.stats();
  run.decisions = engine.decisions();
  std::vector<double> times;
  times.reserve(run.filtered.size());
  for (const FusedSample& f : run.filtered) times.push_back(f.t);
  if (opt.relative_motion) {
    std::vector<PlanarMat> P_at;
    const auto cross = filtered_cross_covariances<PlanarMotionModel>(engine.records(), engine.ekf().Q(), engine.ekf().P(),
                                                                     engine.time(), times, &P_at);
    attach_relative(run.filtered, cross, &P_at, run.heading_hypothesis);
  }
  if (opt.smooth) {
    std::vector<PlanarMat> lag_one;
    const auto sm = rts_smooth_at<PlanarMotionModel>(engine.records(), engine.ekf().Q(), engine.ekf().x(),
                                                     engine.ekf().P(), engine.time(), times,
                                                     opt.relative_motion ? &lag_one : nullptr);
    run.smoothed = run.filtered;
    for (std::size_t i = 0; i < sm.size(); ++i) {
      run.smoothed[i].x = sm[i].x;
      run.smoothed[i].P = sm[i].P;
    }
    if (opt.relative_motion) attach_relative(run.smoothed, lag_one, nullptr, run.heading_hypothesis);
  }
  run.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return run;
}

Trajectory to_trajectory(const std::vector<FusedSample>& samples) {
  Trajectory t;
  t.reserve(samples.size());
  for (const FusedSample& s : samples) {
    StampedPose p;
    p.t = s.t;
    p.p = {s.x[S::kX], s.x[S::kY], 0.0};
    p.q = quat_from_yaw(s.x[S::kYaw]);
    t.push_back(p);
  }
  return t;
}

std::string format_diagnostics(const std::vector<FusedSample>& samples) {
  static const char* units[S::kDim] = {"m", "m", "rad", "mps", "mps", "radps", "mps2", "mps2", "radps", "sprad"};
  fmt::memory_buffer b;
  auto out = std::back_inserter(b);
  fmt::format_to(out, "# timed_out bits: 1 ips, 2 wheels, 4 imu_gyro, 8 imu_accel, 16 vo, 32 no sensor within sensor_timeout\n");
  fmt::format_to(out, "t_s");
  for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{}_{}", S::kNames[i], units[i]);
  for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",std_{}_{}", S::kNames[i], units[i]);
  fmt::format_to(out, ",cov_x_y_m2,timed_out,healthy");
  for (const auto& n : kPlanarSensorNames) fmt::format_to(out, ",{}_accepted,{}_rejected", n, n);
  // The relative-motion covariance, when any sample has it (rel_ok 0: this one has not).
  const bool relative = std::any_of(samples.begin(), samples.end(), [](const FusedSample& s) { return s.has_relative; });
  if (relative) fmt::format_to(out, ",rel_ok,rel_cov_x_x_m2,rel_cov_x_y_m2,rel_cov_x_yaw_mrad,rel_cov_y_y_m2,rel_cov_y_yaw_mrad,rel_cov_yaw_yaw_rad2");
  fmt::format_to(out, "\n");
  for (const FusedSample& s : samples) {
    fmt::format_to(out, "{:.6f}", s.t);
    for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{:.9g}", s.x[i]);
    for (int i = 0; i < S::kDim; ++i) fmt::format_to(out, ",{:.6g}", std::sqrt(std::max(s.P(i, i), 0.0)));
    fmt::format_to(out, ",{:.6g},{},{:d}", s.P(S::kX, S::kY), s.timed_out, s.healthy ? 1 : 0);
    for (std::size_t k = 0; k < s.accepted.size(); ++k) fmt::format_to(out, ",{},{}", s.accepted[k], s.rejected[k]);
    if (relative) {
      const Eigen::Matrix3d& R = s.rel_cov;
      fmt::format_to(out, ",{:d},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}", s.has_relative ? 1 : 0, R(0, 0), R(0, 1), R(0, 2), R(1, 1), R(1, 2), R(2, 2));
    }
    fmt::format_to(out, "\n");
  }
  return fmt::to_string(b);
}

}  // namespace fusionmap::fusion
