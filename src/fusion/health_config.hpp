#pragma once
// The health monitor's options (fusion/health.hpp; the `health` section of the fusion config).
#include <string>

namespace fusionmap::fusion {

struct HealthConfig {
  bool enabled = true;              ///< Run the checks at all.
  int window = 40;                  ///< Absolute measurements in the lost and consistency window.
  double max_gated_fraction = 0.5;  ///< Lost: more than this share of the window gated.
  double max_mean_nis = 10.0;       ///< Inconsistent: mean NIS/dof of the window's accepted ones above this.
  double max_position_std_m = 3.0;  ///< Position std (the larger axis) above this: unhealthy, m.
  double max_speed_mps = 5.0;       ///< Planar speed above this: unhealthy, m/s.
  double max_yaw_rate_radps = 20.0; ///< Yaw rate above this: unhealthy, rad/s.
  bool reset = true;                ///< On a failure, re-localise from the next absolute measurements.
  int max_resets = 10;              ///< At most this many resets in a run; then it stays unhealthy.

  /// Throws ConfigError naming the key (health.<key>) of `source` for a value out of range.
  void check(const std::string& source) const;
};

}  // namespace fusionmap::fusion
