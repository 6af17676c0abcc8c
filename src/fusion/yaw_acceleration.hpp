#pragma once
// The yaw acceleration, from the gyro's recent yaw rates, for the accelerometer's lever arm.
//
// An accelerometer mounted at r from base_link reads a + alpha x r + w x (w x r). The filter's
// state has the yaw rate w, so the accelerometer model predicts the centripetal term, but not
// the yaw acceleration alpha. In a turn's onset alpha x r is not small: 1.2 rad/s^2 at the
// D435i's 0.11 m lever arm is 0.13 m/s^2 sideways, more than the accelerometer's noise. This
// estimator fits a line through the yaw rates of the last `window_s` seconds (least squares) and
// gives its slope. Only samples already received are used, so it is causal; it lags by about half
// the window. Fixed capacity: no heap work per sample.
#include <array>
#include <cstddef>

namespace fusionmap::fusion {

class YawAccelerationEstimator {
 public:
  static constexpr std::size_t kCapacity = 64;  ///< Samples kept (the window is cut to these).

  /// `window_s` <= 0 turns it off: estimate() then returns 0.
  explicit YawAccelerationEstimator(double window_s) : window_s_(window_s) {}

  /// Adds a yaw-rate sample (rad/s) at time t (s); stamps must not decrease.
  void add(double t, double yaw_rate_radps) {
    ring_[(head_ + size_) % kCapacity] = {t, yaw_rate_radps};
    if (size_ < kCapacity) {
      ++size_;
    } else {
      head_ = (head_ + 1) % kCapacity;
    }
  }

  /// Slope of the yaw rate over the samples in (t - window_s, t], rad/s^2; 0 with fewer than
  /// three samples there or when turned off.
  double estimate(double t) const {
    if (!(window_s_ > 0.0)) return 0.0;
    double n = 0, st = 0, sw = 0, stt = 0, stw = 0;
    for (std::size_t i = 0; i < size_; ++i) {
      const Sample& s = ring_[(head_ + i) % kCapacity];
      if (s.t <= t - window_s_ || s.t > t) continue;
      const double dt = s.t - t;  // Centred on t, for conditioning.
      n += 1;
      st += dt;
      sw += s.w;
      stt += dt * dt;
      stw += dt * s.w;
    }
    if (n < 3) return 0.0;
    const double den = n * stt - st * st;
    return den > 0.0 ? (n * stw - st * sw) / den : 0.0;
  }

 private:
  struct Sample {
    double t = 0.0, w = 0.0;
  };
  double window_s_;
  std::array<Sample, kCapacity> ring_{};
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace fusionmap::fusion
