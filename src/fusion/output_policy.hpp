#pragma once
// When a live node publishes its estimate, and at which time: robot_localization's rules, with a
// bound on how far it predicts.
//   - New measurements since the last output: at the filter's time, or predicted to now with
//     predict_to_current_time.
//   - Nothing new for longer than sensor_timeout: predicted to now (robot_localization's predict
//     cycle), so that the TF keeps coming through a gap in the inputs...
//   - ...but only up to max_prediction_s past the last measurement. Beyond it the inputs are
//     taken as stopped: nothing is published until they resume, and a notice says so, rather
//     than extrapolating the last velocity for ever.
//   - A clock far ahead of the measurements' stamps (a bag played without use_sim_time) is never
//     predicted to: estimates come at their measurement time, with a notice.
// Stamps never repeat or go back.
#include <optional>
#include <string>

namespace fusionmap::fusion {

struct OutputPolicyOptions {
  double sensor_timeout_s = 0.1;        ///< robot_localization's sensor_timeout, s.
  bool predict_to_current_time = false;  ///< robot_localization's predict_to_current_time.
  double max_prediction_s = 2.0;         ///< The furthest an output is predicted past the last measurement, s.
};

class OutputPolicy {
 public:
  explicit OutputPolicy(OutputPolicyOptions o) : o_(o) {}
  /// The time to publish at, given the latest measurement's time and the clock's; nullopt when
  /// there is nothing to publish.
  std::optional<double> at(double t_filter, double now);
  /// A line for the log when the inputs stopped or resumed, or the clock runs ahead (then cleared).
  std::optional<std::string> take_notice();
  /// Forgets the last output (after the filter was reset).
  void reset();

 private:
  enum class State { kLive, kStopped, kClockAhead };
  void enter(State s, double lag);

  OutputPolicyOptions o_;
  double last_ = -1e300;
  State state_ = State::kLive;
  std::optional<std::string> notice_;
};

}  // namespace fusionmap::fusion
