#include "fusion/planar_inputs.hpp"

#include <algorithm>
#include <cmath>

namespace fusionmap::fusion {

namespace {
constexpr double kMovingMps = 1e-3;  ///< As calibrate_imu: a wheel speed above this is motion.
/// Without any wheel message, the rest calibration decides this long after its window.
constexpr double kNoWheelsWait = 2.0;
}  // namespace

PlanarInputs::PlanarInputs(const FusionConfig& cfg, const Calibration& calibration)
    : cfg_(cfg), mounts_(resolve_mounts(cfg, calibration, &rep_.mounts)) {
  rest_.calibration = calibration;
  calibrating_ = cfg_.imu.enabled && cfg_.imu.calibrate_at_rest_s > 0;
  if (!calibrating_) rep_.imu_calibration_note = "off";
  lever_term_ = cfg_.imu.enabled && cfg_.imu.config[kRlAx] && cfg_.imu.angular_acceleration_window_s > 0.0;
}

void PlanarInputs::ips_fix(const IpsFix& f, std::vector<Measurement>& out) {
  if (!cfg_.ips.enabled || !cfg_.ips.config[kRlX]) return;
  if (!f.valid()) {
    ++rep_.ips_invalid;
    return;
  }
  out.push_back(ips_fix_measurement(f, cfg_, mounts_, ips_seq_++));
}

void PlanarInputs::ips_heading(const IpsHeading& h, std::vector<Measurement>& out) {
  if (!cfg_.ips_heading.enabled) return;
  out.push_back(ips_heading_measurement(h, cfg_, mounts_, heading_seq_++));
}

void PlanarInputs::body_twist(const TwistSample& s, std::vector<Measurement>& out) {
  if (!cfg_.wheels.enabled) return;
  push_body_twist(s, cfg_, twist_seq_++, out);
  if (calibrating_) {
    rest_.body_twist.push_back(s);
    try_calibrate(false, out);
  }
}

void PlanarInputs::imu(const ImuSample& s, std::vector<Measurement>& out) {
  if (!cfg_.imu.enabled) return;
  last_imu_t_ = std::max(last_imu_t_, s.t);
  if (calibrating_) {
    rest_.imu.push_back(s);
    try_calibrate(false, out);
    return;
  }
  emit_imu(s, out);
}

void PlanarInputs::flush(std::vector<Measurement>& out) {
  if (calibrating_) try_calibrate(true, out);
  release_accel(out, true);
}

double PlanarInputs::held_from() const {
  double t = std::numeric_limits<double>::infinity();
  if (calibrating_) {
    for (const ImuSample& s : rest_.imu) t = std::min(t, s.t);
  }
  for (const ImuSample& s : accel_held_) t = std::min(t, s.t);
  return t;
}

void PlanarInputs::try_calibrate(bool at_end, std::vector<Measurement>& out) {
  if (rest_.imu.empty() && !at_end) return;
  if (!at_end && !rest_.imu.empty()) {
    // calibrate_imu's window: from the first IMU sample until the wheels first move, at most
    // calibrate_at_rest_s. It is decided once the wheels have moved inside it or passed it, and
    // the IMU has covered it.
    double t0 = rest_.imu.front().t;
    for (const ImuSample& s : rest_.imu) t0 = std::min(t0, s.t);
    double end = t0 + cfg_.imu.calibrate_at_rest_s;
    bool wheels_decided = !cfg_.wheels.enabled;
    for (const TwistSample& w : rest_.body_twist) {
      if (w.t > end) {
        wheels_decided = true;
        break;
      }
      if (std::abs(w.vx) > kMovingMps || std::abs(w.vyaw) > kMovingMps) {
        end = w.t;
        wheels_decided = true;
        break;
      }
    }
    if (!wheels_decided && last_imu_t_ < end + kNoWheelsWait) return;
    if (last_imu_t_ < end) return;
  }
  calibrating_ = false;
  std::vector<ImuSample> imu = rest_.imu;
  std::stable_sort(imu.begin(), imu.end(), [](const ImuSample& a, const ImuSample& b) { return a.t < b.t; });
  calibrate_imu(rest_, imu, cfg_, mounts_.T_base_imu.linear(), rep_);
  rest_.imu.clear();
  rest_.body_twist.clear();
  for (const ImuSample& s : imu) emit_imu(s, out);
}

void PlanarInputs::emit_imu(const ImuSample& s, std::vector<Measurement>& out) {
  if (s.kind == ImuKind::kGyro) {
    last_gyro_t_ = std::max(last_gyro_t_, s.t);
    if (lever_term_) yaw_rates_.push_back({s.t, (mounts_.T_base_imu.linear() * s.v).z()});
    if (std::optional<Measurement> m = imu_measurement(s, cfg_, mounts_, rep_, yaw_rates_, gyro_seq_)) {
      out.push_back(std::move(*m));
      ++gyro_seq_;
    }
    release_accel(out, false);
    return;
  }
  if (lever_term_) {
    accel_held_.push_back(s);
    release_accel(out, false);
    return;
  }
  if (std::optional<Measurement> m = imu_measurement(s, cfg_, mounts_, rep_, yaw_rates_, accel_seq_)) {
    out.push_back(std::move(*m));
    ++accel_seq_;
  }
}

void PlanarInputs::release_accel(std::vector<Measurement>& out, bool all) {
  std::size_t k = 0;
  for (; k < accel_held_.size(); ++k) {
    const ImuSample& s = accel_held_[k];
    if (!all && !(last_gyro_t_ > s.t)) break;  // A gyro sample at or before s.t may still come.
    if (std::optional<Measurement> m = imu_measurement(s, cfg_, mounts_, rep_, yaw_rates_, accel_seq_)) {
      out.push_back(std::move(*m));
      ++accel_seq_;
    }
  }
  accel_held_.erase(accel_held_.begin(), accel_held_.begin() + static_cast<std::ptrdiff_t>(k));
  // The lever-arm term looks back one window: older yaw rates are no longer needed.
  if (lever_term_ && yaw_rates_.size() > 4096) {
    const double keep_from = (accel_held_.empty() ? last_gyro_t_ : accel_held_.front().t) -
                             2.0 * cfg_.imu.angular_acceleration_window_s;
    const auto it = std::lower_bound(yaw_rates_.begin(), yaw_rates_.end(), keep_from,
                                     [](const YawRateSample& r, double t) { return r.t < t; });
    yaw_rates_.erase(yaw_rates_.begin(), it);
  }
}

}  // namespace fusionmap::fusion
