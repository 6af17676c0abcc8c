#pragma once
// Each source's state for a live node's /diagnostics, as robot_localization reports its topics
// there: the receive rate over the last seconds and what the filter did with the measurements,
// and a warning when a source is silent, or when its measurements are mostly gated or too old.
#include <deque>
#include <string>
#include <vector>

#include "fusion/engine.hpp"

namespace fusionmap::fusion {

/// diagnostic_msgs/DiagnosticStatus's levels.
enum class HealthLevel : int { kOk = 0, kWarn = 1, kError = 2 };

struct SourceHealth {
  std::string topic;
  HealthLevel level = HealthLevel::kOk;
  std::string message;     ///< One line: the rate, or what is wrong.
  long messages = 0;       ///< Received since the start.
  double rate_hz = 0.0;    ///< Over the last rate_window_s.
  double silent_s = -1.0;  ///< Since the last message (-1: none yet).
  SensorStats stats;       ///< The engine's outcomes for its measurements.
};

struct SourceHealthOptions {
  double rate_window_s = 5.0;   ///< The rate's window, s.
  double silent_after_s = 2.0;  ///< A source without a message for longer is silent (WARN).
  double max_gated = 0.2;       ///< A larger share of gated measurements is a WARN.
  double max_too_old = 0.1;     ///< A larger share of measurements arriving too late is a WARN.
};

/// Counts each source's messages by receipt time.
class SourceHealthMonitor {
 public:
  SourceHealthMonitor(std::vector<std::string> topics, SourceHealthOptions o = {});
  void received(int source, double t_receipt);
  /// Forgets every count (the clock went back and the estimates restarted).
  void reset() { counts_.assign(counts_.size(), Counts{}); }
  /// Every source's state at clock time `now`, with its engine statistics (`stats[i]`, or none).
  std::vector<SourceHealth> report(double now, const std::vector<SensorStats>& stats) const;

 private:
  struct Counts {
    long messages = 0;
    double last = -1e300;
    std::deque<double> recent;  ///< Receipt times within the rate window.
  };
  std::vector<std::string> topics_;
  SourceHealthOptions o_;
  std::vector<Counts> counts_;
};

}  // namespace fusionmap::fusion
