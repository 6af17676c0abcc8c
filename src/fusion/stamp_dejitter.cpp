#include "fusion/stamp_dejitter.hpp"

#include <algorithm>
#include <cmath>

namespace fusionmap::fusion {

namespace {
/// Relative over-estimate of the period: 0.1 % is 0.02 ms per 20 ms step, far below the jitter,
/// and enough for the envelope to catch up with the fastest arrivals within a few steps.
constexpr double kCatchUp = 1e-3;
}  // namespace

DejitteredStamps dejitter_stamps(const std::vector<double>& arrival) {
  DejitteredStamps out;
  out.t = arrival;
  if (arrival.size() < static_cast<std::size_t>(kDejitterMinSamples)) return out;
  std::vector<double> diffs(arrival.size() - 1);
  for (std::size_t k = 1; k < arrival.size(); ++k) diffs[k - 1] = arrival[k] - arrival[k - 1];
  std::nth_element(diffs.begin(), diffs.begin() + diffs.size() / 2, diffs.end());
  const double T = diffs[diffs.size() / 2];
  if (!(T > 0)) return out;
  out.period_s = T;
  for (std::size_t k = 1; k < arrival.size(); ++k) {
    const double steps = std::max(1.0, std::round((arrival[k] - arrival[k - 1]) / T));
    out.t[k] = std::min(arrival[k], out.t[k - 1] + steps * T * (1.0 + kCatchUp));
  }
  return out;
}

}  // namespace fusionmap::fusion
