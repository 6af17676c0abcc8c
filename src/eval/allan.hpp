#pragma once
// Overlapping Allan deviation of a uniformly sampled rate signal (IEEE Std 952): for cluster
// time tau = m dt, sigma^2(tau) = 1 / (2 tau^2 (N - 2m)) sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2,
// where theta is the integrated signal. White rate noise of density N gives sigma = N / sqrt(tau).
#include <vector>

namespace fusionmap {

struct AllanPoint {
  double tau_s = 0.0;
  double adev = 0.0;
};

/// Allan deviation at cluster sizes spaced about `points_per_decade` per decade, up to N/4 samples.
std::vector<AllanPoint> allan_deviation(const std::vector<double>& rate, double dt, int points_per_decade = 10);

}  // namespace fusionmap
