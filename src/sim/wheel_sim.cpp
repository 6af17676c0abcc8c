#include "sim/wheel_sim.hpp"

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"

namespace fusionmap {

void WheelSimOptions::validate(const std::string& where) const {
  auto need = [&](bool ok, const char* key, const char* why) {
    if (!ok) throw ConfigError(where, std::string("sensors.wheels.") + key, why);
  };
  need(rate_hz > 0 && rate_hz <= 1000, "rate_hz", "must be in (0, 1000]");
  need(time_jitter_s >= 0 && time_jitter_s < 0.25 / rate_hz, "time_jitter_s", "must be >= 0 and < a quarter period");
  need(left_radius_scale > 0.5 && left_radius_scale < 1.5, "left_radius_scale", "must be in (0.5, 1.5)");
  need(right_radius_scale > 0.5 && right_radius_scale < 1.5, "right_radius_scale", "must be in (0.5, 1.5)");
  need(wheelbase_scale > 0.5 && wheelbase_scale < 1.5, "wheelbase_scale", "must be in (0.5, 1.5)");
  need(slip_per_radps >= 0, "slip_per_radps", "must be >= 0");
  need(slip_per_mps2 >= 0, "slip_per_mps2", "must be >= 0");
  need(slip_noise >= 0, "slip_noise", "must be >= 0");
  need(stamp_delay_min_s >= 0 && stamp_delay_min_s <= stamp_delay_max_s && stamp_delay_max_s < 0.5 / rate_hz,
       "stamp_delay_min_s", "must satisfy 0 <= min <= max < half a period");
  need(counter_bits == 0 || (counter_bits >= 8 && counter_bits <= 62), "counter_bits", "must be 0 (no wrap) or 8..62");
}

std::vector<WheelTicks> simulate_wheels(const WheelSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                        Rng& rng) {
  const double r_left = calib.wheel_radius_m * opt.left_radius_scale;
  const double r_right = calib.wheel_radius_m * opt.right_radius_scale;
  const double half_base = 0.5 * calib.wheelbase_m * opt.wheelbase_scale;
  const double ticks_per_rad = calib.ticks_per_rev / (2.0 * kPi);
  constexpr double kSubstep = 1e-3;

  std::vector<WheelTicks> out;
  // Wheel rotation angles, rad. The encoders start at a random point within a tick, as a real
  // encoder does, so that quantisation errors differ between runs.
  double phi_left = rng.uniform() / ticks_per_rad, phi_right = rng.uniform() / ticks_per_rad;
  const int64_t tick0_left = static_cast<int64_t>(std::floor(phi_left * ticks_per_rad));
  const int64_t tick0_right = static_cast<int64_t>(std::floor(phi_right * ticks_per_rad));
  double t_prev = 0.0, stamp_prev = -1e300;
  const double period = 1.0 / opt.rate_hz;
  // A counter of counter_bits starts anywhere in its range (the writer wraps it).
  const int64_t counter0_left = opt.counter_bits ? static_cast<int64_t>(rng.uniform() * std::ldexp(1.0, opt.counter_bits)) : 0;
  const int64_t counter0_right = opt.counter_bits ? static_cast<int64_t>(rng.uniform() * std::ldexp(1.0, opt.counter_bits)) : 0;
  for (int k = 0;; ++k) {
    const double t = k * period + (k == 0 ? 0.0 : rng.normal(0.0, opt.time_jitter_s));
    if (t > gt.duration()) break;
    const double slip_noise = rng.normal(0.0, opt.slip_noise);
    const double stamp = std::max(t + rng.uniform(opt.stamp_delay_min_s, opt.stamp_delay_max_s), stamp_prev);
    stamp_prev = stamp;
    // Integrate each wheel's rotation from t_prev to t with midpoint substeps. Slip makes the wheel
    // turn more than rolling without slip would need: worse in turns and when accelerating.
    const int n = std::max(1, static_cast<int>(std::ceil((t - t_prev) / kSubstep)));
    const double h = (t - t_prev) / n;
    for (int i = 0; i < n; ++i) {
      const KinematicState s = gt.at(t_prev + (i + 0.5) * h);
      const double slip = 1.0 + opt.slip_per_radps * std::abs(s.w) + opt.slip_per_mps2 * std::abs(s.a) + slip_noise;
      phi_left += (s.v - s.w * half_base) * slip / r_left * h;
      phi_right += (s.v + s.w * half_base) * slip / r_right * h;
    }
    t_prev = t;
    out.push_back({stamp, counter0_left + static_cast<int64_t>(std::floor(phi_left * ticks_per_rad)) - tick0_left,
                   counter0_right + static_cast<int64_t>(std::floor(phi_right * ticks_per_rad)) - tick0_right});
  }
  return out;
}

}  // namespace fusionmap
