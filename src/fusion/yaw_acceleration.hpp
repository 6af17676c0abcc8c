#pragma once
// The yaw acceleration, from the gyro's yaw rates, for the accelerometer's lever arm.
//
// An accelerometer mounted at r from base_link reads a + alpha x r + w x (w x r). The filter's
// state has the yaw rate w, so the accelerometer model predicts the centripetal term, but not
// the yaw acceleration alpha. In a turn's onset alpha x r is not small: 1.2 rad/s^2 at the
// D435i's 0.11 m lever arm is 0.13 m/s^2 sideways, more than the accelerometer's noise. This fits
// a line through the yaw rates of the last `window_s` seconds (least squares) and gives its slope.
// Only samples stamped at or before t are used, so it is causal; it lags by about half the window.
#include <vector>

namespace fusionmap::fusion {

struct YawRateSample {
  double t = 0.0;        ///< s
  double rate = 0.0;     ///< rad/s; a constant bias does not change the slope.
};

/// Slope of the yaw rate over the samples in (t - window_s, t], rad/s^2, from `rates` sorted by
/// time. 0 when window_s <= 0, and when those samples are fewer than 3 or span less than half the
/// window (a slope from a few samples close together is mostly noise: three 200 Hz samples of
/// 0.007 rad/s noise give 1.4 rad/s^2 of std).
double yaw_acceleration(const std::vector<YawRateSample>& rates, double t, double window_s);

}  // namespace fusionmap::fusion
