#pragma once
// A rest-to-rest move along one coordinate (distance or angle) with raised-cosine velocity
// ramps: velocity and acceleration are continuous, |rate| <= rate_max and |accel| <= accel_max.
//   ramp up   v(t) = vp (1 - cos(pi t / Tr)) / 2,  Tr = pi vp / (2 a_max)
//   cruise    v = vp
//   ramp down the mirror image.
// A move too short to reach rate_max uses the peak vp = sqrt(2 a_max d / pi) with no cruise.
namespace fusionmap {

class SmoothMove {
 public:
  SmoothMove() = default;
  /// `distance` may be negative (a move backwards or a right turn); rate_max and accel_max > 0.
  SmoothMove(double distance, double rate_max, double accel_max);

  double duration() const { return 2.0 * ramp_s_ + cruise_s_; }
  double distance() const { return sign_ * distance_; }
  double peak_rate() const { return sign_ * peak_; }
  /// Position, rate and acceleration at time t in [0, duration()] (clamped outside).
  double position(double t) const;
  double rate(double t) const;
  double accel(double t) const;

 private:
  double sign_ = 1.0;
  double distance_ = 0.0;  ///< |distance|.
  double peak_ = 0.0;      ///< Peak |rate|.
  double ramp_s_ = 0.0;
  double cruise_s_ = 0.0;
};

}  // namespace fusionmap
