#include "fusion/yaw_acceleration.hpp"

#include <algorithm>

namespace fusionmap::fusion {

double yaw_acceleration(const std::vector<YawRateSample>& rates, double t, double window_s) {
  if (!(window_s > 0.0)) return 0.0;
  const auto by_time = [](const YawRateSample& s, double x) { return s.t < x; };
  // First sample after t - window_s, and one past the last at or before t.
  auto first = std::lower_bound(rates.begin(), rates.end(), t - window_s, by_time);
  while (first != rates.end() && first->t <= t - window_s) ++first;
  const auto last = std::upper_bound(rates.begin(), rates.end(), t,
                                     [](double x, const YawRateSample& s) { return x < s.t; });
  if (last - first < 3 || (last - 1)->t - first->t < 0.5 * window_s) return 0.0;
  double n = 0, st = 0, sw = 0, stt = 0, stw = 0;
  for (auto it = first; it != last; ++it) {
    const double dt = it->t - t;  // Centred near the samples, for conditioning.
    n += 1;
    st += dt;
    sw += it->rate;
    stt += dt * dt;
    stw += dt * it->rate;
  }
  const double den = n * stt - st * st;  // n^2 times the stamps' variance: > 0, since they span >= window/2.
  return (n * stw - st * sw) / den;
}

}  // namespace fusionmap::fusion
