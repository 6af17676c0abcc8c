#include "fusion/health.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"

namespace fusionmap::fusion {

void HealthConfig::check(const std::string& source) const {
  if (window < 5 || window > 10000) throw ConfigError(source, "health.window", "must be in [5, 10000] measurements");
  if (!(max_gated_fraction > 0 && max_gated_fraction <= 1)) {
    throw ConfigError(source, "health.max_gated_fraction", "must be in (0, 1]");
  }
  auto positive = [&](double v, const char* key) {
    if (!(v > 0)) throw ConfigError(source, fmt::format("health.{}", key), "must be > 0 (.inf disables the check)");
  };
  positive(max_mean_nis, "max_mean_nis");
  positive(max_position_std_m, "max_position_std_m");
  positive(max_speed_mps, "max_speed_mps");
  positive(max_yaw_rate_radps, "max_yaw_rate_radps");
  if (max_resets < 0) throw ConfigError(source, "health.max_resets", "must be >= 0");
}

const char* to_string(HealthIssue i) {
  switch (i) {
    case HealthIssue::kNone: return "healthy";
    case HealthIssue::kLost: return "lost";
    case HealthIssue::kInconsistent: return "inconsistent";
    case HealthIssue::kCovariance: return "covariance_bound";
    case HealthIssue::kSpeed: return "speed_limit";
    case HealthIssue::kYawRate: return "yaw_rate_limit";
    case HealthIssue::kNotFinite: return "not_finite";
  }
  return "?";
}

HealthMonitor::HealthMonitor(HealthConfig cfg, int absolute_sensor, bool bounded)
    : cfg_(cfg), absolute_(absolute_sensor), bounded_(bounded) {}

void HealthMonitor::restart() {
  window_.clear();
  recovering_ = true;
  healthy_ = false;
}

HealthIssue HealthMonitor::check_window() {
  if (static_cast<int>(window_.size()) < cfg_.window) return HealthIssue::kNone;
  int gated = 0, dof = 0;
  double nis = 0.0;
  for (const Entry& e : window_) {
    gated += e.gated;
    if (e.accepted) {
      nis += e.nis;
      dof += e.dim;
    }
  }
  if (gated > cfg_.max_gated_fraction * cfg_.window) {
    detail_ = fmt::format("{} of the last {} absolute measurements gated", gated, cfg_.window);
    return HealthIssue::kLost;
  }
  if (dof > 0 && nis / dof > cfg_.max_mean_nis) {
    detail_ = fmt::format("mean NIS/dof {:.1f} over the last {} absolute measurements", nis / dof, cfg_.window);
    return HealthIssue::kInconsistent;
  }
  return HealthIssue::kNone;
}

HealthIssue HealthMonitor::check_state(bool finite, double speed, double yaw_rate, double pos_var,
                                       std::string& detail) const {
  if (!cfg_.enabled) return HealthIssue::kNone;
  if (!finite) {
    detail = "state or covariance not finite";
    return HealthIssue::kNotFinite;
  }
  if (speed > cfg_.max_speed_mps) {
    detail = fmt::format("speed {:.3g} m/s above {} m/s", speed, cfg_.max_speed_mps);
    return HealthIssue::kSpeed;
  }
  if (std::abs(yaw_rate) > cfg_.max_yaw_rate_radps) {
    detail = fmt::format("yaw rate {:.3g} rad/s above {} rad/s", yaw_rate, cfg_.max_yaw_rate_radps);
    return HealthIssue::kYawRate;
  }
  const double pos_std = std::sqrt(std::max(pos_var, 0.0));
  if (bounded_ && pos_std > cfg_.max_position_std_m) {
    detail = fmt::format("position std {:.3g} m above {} m", pos_std, cfg_.max_position_std_m);
    return HealthIssue::kCovariance;
  }
  return HealthIssue::kNone;
}

void HealthMonitor::observe(int sensor, const CorrectResult& r) {
  if (absolute_ < 0 || sensor != absolute_ || !(r.accepted || r.reason == Rejection::kGate)) return;
  window_.push_back({r.reason == Rejection::kGate, r.nis, r.dim, r.accepted});
  if (static_cast<int>(window_.size()) > cfg_.window) window_.pop_front();
}

HealthIssue HealthMonitor::settle(HealthIssue issue) {
  const bool window_full = absolute_ < 0 || static_cast<int>(window_.size()) >= cfg_.window;
  if (issue == HealthIssue::kNone) {
    if (!recovering_ || window_full) {
      recovering_ = false;
      healthy_ = true;
    }
    return HealthIssue::kNone;
  }
  // A new failure: the filter was healthy, or a full window has passed since the last one and it
  // still fails (the reset did not bring it back).
  const bool fresh = healthy_ || (absolute_ >= 0 && window_full);
  healthy_ = false;
  recovering_ = true;
  if (!fresh) return HealthIssue::kNone;
  window_.clear();  // The next failure report needs a new full window.
  return issue;
}

}  // namespace fusionmap::fusion
