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
#include <algorithm>
#include <cmath>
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

/// What the health monitor found over a run (fusion/health.hpp).
struct HealthReport {
  std::vector<HealthEvent> events;  ///< Each failure, in time order.
  long unhealthy_outputs = 0;       ///< Outputs written while the filter was not healthy.
  int resets_scheduled = 0;         ///< Resets pushed into the engine.
  long resets = 0;                  ///< Resets the final filter applied (FusionEngine::resets()).
  bool ok() const { return events.empty() && unhealthy_outputs == 0; }
};

class HealthMonitor {
 public:
  /// `absolute_sensor`: the sensor whose gating (-1: none, the window checks are off) and NIS the window holds. `bounded`: whether an
  /// absolute sensor is fused at all; without one (dead reckoning) the position covariance grows
  /// by design and its bound is not checked.
  HealthMonitor(HealthConfig cfg, int absolute_sensor, bool bounded);

  /// Feeds one push result of the engine (sensor `sensor`) and the filter's state after it.
  /// Returns the issue found now (kNone when healthy). `S`: the state layout (PlanarState or
  /// Full3DState), for the indices of x, y, vx, vy and vyaw.
  template <class S>
  HealthIssue update(int sensor, const CorrectResult& r, const Vec<S::kDim>& x, const Mat<S::kDim>& P);
  /// The state checks alone (finite, speed, yaw rate, covariance bound) on one estimate, with
  /// `detail` set when one fails: what every output row must pass to be marked healthy.
  template <class S>
  HealthIssue state_issue(const Vec<S::kDim>& x, const Mat<S::kDim>& P, std::string& detail) const;
  /// After a reset: the window restarts, and the filter is unhealthy until it is full again.
  void restart();
  bool healthy() const { return healthy_; }
  const std::string& detail() const { return detail_; }

 private:
  HealthIssue check_window();
  /// The state checks on the values they need (speed, yaw rate, the larger position variance).
  HealthIssue check_state(bool finite, double speed, double yaw_rate, double pos_var, std::string& detail) const;
  /// What update() does once the issue of this measurement is known.
  HealthIssue settle(HealthIssue issue);
  void observe(int sensor, const CorrectResult& r);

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

/// The state checks of the 3D path (fuse-bag and the live node), in one place: after every
/// measurement, and on every output row. There is no absolute-sensor window and no reset there:
/// a failure is recorded in the report (once per stretch) and said in the log and /diagnostics.
template <class S>
class StateHealth {
 public:
  explicit StateHealth(const HealthConfig& cfg) : monitor_(cfg, -1, false) {}
  /// After the engine took a measurement of `sensor` (result r) at its time t. Returns the issue
  /// found now (kNone when healthy, or when the stretch was already failing).
  HealthIssue after_push(double t, int sensor, const CorrectResult& r, const Vec<S::kDim>& x, const Mat<S::kDim>& P,
                         HealthReport& report) {
    const HealthIssue issue = monitor_.update<S>(sensor, r, x, P);
    if (issue != HealthIssue::kNone) report.events.push_back({t, issue, monitor_.detail(), false});
    return issue;
  }
  /// An output row at t: whether it is healthy (the monitor, and the row's own state checks).
  bool output(double t, const Vec<S::kDim>& x, const Mat<S::kDim>& P, HealthReport& report) const {
    std::string detail;
    const HealthIssue row = monitor_.state_issue<S>(x, P, detail);
    if (monitor_.healthy() && row != HealthIssue::kNone) {
      report.events.push_back({t, row, "the output predicted to this time: " + detail, false});
    }
    const bool ok = monitor_.healthy() && row == HealthIssue::kNone;
    if (!ok) ++report.unhealthy_outputs;
    return ok;
  }
  bool healthy() const { return monitor_.healthy(); }
  const std::string& detail() const { return monitor_.detail(); }

 private:
  HealthMonitor monitor_;
};

template <class S>
HealthIssue HealthMonitor::state_issue(const Vec<S::kDim>& x, const Mat<S::kDim>& P, std::string& detail) const {
  return check_state(x.allFinite() && P.allFinite(), std::hypot(x[S::kVx], x[S::kVy]), x[S::kVyaw],
                     std::max(P(S::kX, S::kX), P(S::kY, S::kY)), detail);
}

template <class S>
HealthIssue HealthMonitor::update(int sensor, const CorrectResult& r, const Vec<S::kDim>& x, const Mat<S::kDim>& P) {
  if (!cfg_.enabled) return HealthIssue::kNone;
  observe(sensor, r);
  HealthIssue issue = state_issue<S>(x, P, detail_);
  if (issue == HealthIssue::kNone) issue = check_window();
  return settle(issue);
}

}  // namespace fusionmap::fusion
