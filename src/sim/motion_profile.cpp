#include "sim/motion_profile.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"

namespace fusionmap {

SmoothMove::SmoothMove(double distance, double rate_max, double accel_max)
    : sign_(distance < 0 ? -1.0 : 1.0), distance_(std::abs(distance)) {
  if (distance_ == 0.0) return;
  peak_ = rate_max;
  ramp_s_ = kPi * peak_ / (2.0 * accel_max);
  if (peak_ * ramp_s_ > distance_) {  // Too short to reach the cruise rate.
    peak_ = std::sqrt(2.0 * accel_max * distance_ / kPi);
    ramp_s_ = kPi * peak_ / (2.0 * accel_max);
    cruise_s_ = 0.0;
  } else {
    cruise_s_ = (distance_ - peak_ * ramp_s_) / peak_;
  }
}

double SmoothMove::position(double t) const {
  if (distance_ == 0.0) return 0.0;
  t = std::clamp(t, 0.0, duration());
  const double w = kPi / ramp_s_;
  double s;
  if (t < ramp_s_) {
    s = 0.5 * peak_ * (t - std::sin(w * t) / w);
  } else if (t < ramp_s_ + cruise_s_) {
    s = 0.5 * peak_ * ramp_s_ + peak_ * (t - ramp_s_);
  } else {
    const double u = t - ramp_s_ - cruise_s_;
    s = 0.5 * peak_ * ramp_s_ + peak_ * cruise_s_ + 0.5 * peak_ * (u + std::sin(w * u) / w);
  }
  return sign_ * s;
}

double SmoothMove::rate(double t) const {
  if (distance_ == 0.0 || t <= 0.0 || t >= duration()) return 0.0;
  const double w = kPi / ramp_s_;
  if (t < ramp_s_) return sign_ * 0.5 * peak_ * (1.0 - std::cos(w * t));
  if (t < ramp_s_ + cruise_s_) return sign_ * peak_;
  const double u = t - ramp_s_ - cruise_s_;
  return sign_ * 0.5 * peak_ * (1.0 + std::cos(w * u));
}

double SmoothMove::accel(double t) const {
  if (distance_ == 0.0 || t <= 0.0 || t >= duration()) return 0.0;
  const double w = kPi / ramp_s_;
  if (t < ramp_s_) return sign_ * 0.5 * peak_ * w * std::sin(w * t);
  if (t < ramp_s_ + cruise_s_) return 0.0;
  const double u = t - ramp_s_ - cruise_s_;
  return -sign_ * 0.5 * peak_ * w * std::sin(w * u);
}

}  // namespace fusionmap
