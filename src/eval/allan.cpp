#include "eval/allan.hpp"

#include <cmath>
#include <set>

namespace fusionmap {

std::vector<AllanPoint> allan_deviation(const std::vector<double>& rate, double dt, int points_per_decade) {
  std::vector<AllanPoint> out;
  const std::size_t n = rate.size();
  if (n < 8) return out;
  std::vector<double> theta(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) theta[i + 1] = theta[i] + rate[i] * dt;
  std::set<std::size_t> ms;
  for (double e = 0; std::pow(10.0, e) <= n / 4.0; e += 1.0 / points_per_decade) {
    ms.insert(static_cast<std::size_t>(std::floor(std::pow(10.0, e))));
  }
  for (std::size_t m : ms) {
    const double tau = m * dt;
    double sum = 0.0;
    const std::size_t count = theta.size() - 2 * m;
    for (std::size_t k = 0; k < count; ++k) {
      const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
      sum += d * d;
    }
    out.push_back({tau, std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(count)))});
  }
  return out;
}

}  // namespace fusionmap
