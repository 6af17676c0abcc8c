#include "fusion/process_noise.hpp"

#include <algorithm>
#include <cmath>

#include "fusion/state.hpp"

namespace fusionmap::fusion {

double yaw_rate_noise_from_wheels(const std::vector<Measurement>& ms, int wheels) {
  struct Rate {
    double t, w, var;
  };
  std::vector<Rate> rates;
  for (const Measurement& m : ms) {
    if (m.sensor != wheels || m.kind != MeasKind::kWheelTwist) continue;
    for (int j = 0; j < static_cast<int>(m.z.size()); ++j)
      if (m.index[j] == PlanarState::kVyaw) rates.push_back({m.t, m.z[j], m.R(j, j)});
  }
  std::sort(rates.begin(), rates.end(), [](const Rate& a, const Rate& b) { return a.t < b.t; });
  std::vector<double> q;
  for (std::size_t k = 1; k < rates.size(); ++k) {
    const double dt = rates[k].t - rates[k - 1].t;
    if (!(dt > 0)) continue;
    const double dw = rates[k].w - rates[k - 1].w;
    q.push_back(std::max(0.0, dw * dw - rates[k].var - rates[k - 1].var) / dt);
  }
  constexpr std::size_t kMinPairs = 10;
  if (q.size() < kMinPairs) return 0.0;
  const std::size_t i = std::min(q.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(q.size()))) - 1);
  std::nth_element(q.begin(), q.begin() + static_cast<long>(i), q.end());
  return q[i] / 9.0;
}

}  // namespace fusionmap::fusion
