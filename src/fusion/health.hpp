#pragma once
// The filter's health, checked after every measurement, so that it never fails silently.
// A filter is unhealthy when
//  - it is lost: more than max_gated_fraction of the last `window` absolute measurements (IPS
//    fixes or ranges) were gated. A filter that drifted off rejects the very measurements that
//    would bring it back; the gate's forced re-acceptance after N rejections in a row misses a
//    lost filter that still takes one measurement in a few (a range that happens to agree);
//  - it is inconsistent: the window's mean NIS per degree of freedom of the accepted absolute
//    measurements exceeds max_mean_nis (about 1 when R and Q fit the data);
//  - its covariance has grown past max_position_std_m: nothing absolute holds it any more;
//  - its speed or yaw rate is beyond a physical limit for the robot (a divergence on its way).
// On a failure the runner re-localises the filter from the next absolute measurements (a counted
// MeasKind::kReset) when `reset` is on, and marks the outputs unhealthy until the checks pass
// again over a fresh window. `fuse` exits non-zero when any output was unhealthy.
#include <deque>
#include <string>
#include <vector>

#include "fusion/ekf.hpp"
#include "fusion/health_config.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

enum class HealthIssue { kNone, kLost, kInconsistent, kCovariance, kSpeed, kYawRate, kNotFinite };
const char* to_string(HealthIssue i);

/// One state of the monitor over a run: healthy, or not since `since` for `issue`.
struct HealthEvent {
  double t = 0.0;
  HealthIssue issue = HealthIssue::kNone;
  std::string detail;  ///< The figures that failed, for the log.
  bool reset = false;  ///< A reset was scheduled for it.
};

class HealthMonitor {
 public:
  /// `absolute_sensor`: the sensor whose gating and NIS the window holds. `bounded`: whether an
  /// absolute sensor is fused at all; without one (dead reckoning) the position covariance grows
  /// by design and its bound is not checked.
  HealthMonitor(HealthConfig cfg, int absolute_sensor, bool bounded);

  /// Feeds one push result of the engine (sensor `sensor`) and the filter's state after it at
  /// time t. Returns the issue found now (kNone when healthy).
  HealthIssue update(int sensor, const CorrectResult& r, const Vec<PlanarState::kDim>& x,
                     const Mat<PlanarState::kDim>& P, double t);
  /// The state checks alone (finite, speed, yaw rate, covariance bound) on one estimate, with
  /// `detail` set when one fails: what every output row must pass to be marked healthy.
  HealthIssue state_issue(const Vec<PlanarState::kDim>& x, const Mat<PlanarState::kDim>& P, std::string& detail) const;
  /// After a reset: the window restarts, and the filter is unhealthy until it is full again.
  void restart();
  bool healthy() const { return healthy_; }
  const std::string& detail() const { return detail_; }

 private:
  HealthIssue check_window();

  HealthConfig cfg_;
  int absolute_;
  bool bounded_;
  struct Entry {
    bool gated = false;
    double nis = 0.0;
    int dim = 0;
    bool accepted = false;
  };
  std::deque<Entry> window_;
  bool recovering_ = false;  ///< Since a reset or failure: healthy again only once the window refills and passes.
  bool healthy_ = true;
  std::string detail_;
};

}  // namespace fusionmap::fusion
