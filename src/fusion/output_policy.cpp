#include "fusion/output_policy.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace fusionmap::fusion {

std::optional<double> OutputPolicy::at(double t_filter, double now) {
  const double lag = now - t_filter;
  const bool fresh = t_filter > last_;
  std::optional<double> t;
  if (lag > o_.max_prediction_s) {
    // Either the inputs stopped, or the clock is not the stamps' (new data keeps coming).
    // Between two measurements on a clock far ahead, not a stop.
    if (fresh || state_ != State::kClockAhead) enter(fresh ? State::kClockAhead : State::kStopped, lag);
    if (fresh) t = t_filter;
  } else {
    enter(State::kLive, lag);
    if (fresh) {
      t = o_.predict_to_current_time ? std::max(now, t_filter) : t_filter;
    } else if (lag > o_.sensor_timeout_s) {
      t = now;
    }
  }
  if (!t || !(*t > last_)) return std::nullopt;
  last_ = *t;
  return t;
}

void OutputPolicy::enter(State s, double lag) {
  if (s == state_) return;
  if (s == State::kStopped) {
    notice_ = fmt::format("no measurement for {:.1f} s (max_prediction_time {} s): the estimate is not published "
                          "until the inputs resume",
                          lag, o_.max_prediction_s);
  } else if (s == State::kClockAhead) {
    notice_ = fmt::format("the clock is {:.1f} s ahead of the measurements' stamps: estimates are published at their "
                          "measurement time, not predicted to now (a bag played without use_sim_time and --clock?)",
                          lag);
  } else {
    notice_ = "the inputs are back: publishing resumes";
  }
  state_ = s;
}

std::optional<std::string> OutputPolicy::take_notice() {
  std::optional<std::string> n;
  n.swap(notice_);
  return n;
}

void OutputPolicy::reset() {
  last_ = -1e300;
  state_ = State::kLive;
}

}  // namespace fusionmap::fusion
