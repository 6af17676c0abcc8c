#include "fusion/heading_hypotheses.hpp"

#include <algorithm>
#include <stdexcept>

namespace fusionmap::fusion {

HeadingHypotheses::HeadingHypotheses(std::vector<Engine> engines, int score_sensor)
    : engines_(std::move(engines)),
      score_(engines_.size(), 0.0),
      alive_flag_(engines_.size(), true),
      score_sensor_(score_sensor),
      alive_(static_cast<int>(engines_.size())) {
  if (engines_.empty()) throw std::invalid_argument("HeadingHypotheses: no engine");
  if (alive_ == 1) decided_at_ = 0.0;
}

CorrectResult HeadingHypotheses::push(const Measurement& m) {
  CorrectResult best_result;
  for (std::size_t h = 0; h < engines_.size(); ++h) {
    if (!alive_flag_[h]) continue;
    const CorrectResult r = engines_[h].push(m);
    if (alive_ > 1 && m.sensor == score_sensor_ && r.dim > 0 && (r.accepted || r.reason == Rejection::kGate)) {
      score_[h] += std::min(r.nis, kNisCap);
    }
    if (h == best_) best_result = r;
  }
  if (alive_ > 1) prune(m.t);
  return best_result;
}

void HeadingHypotheses::prune(double t) {
  std::size_t best = best_;
  for (std::size_t h = 0; h < engines_.size(); ++h) {
    if (alive_flag_[h] && score_[h] < score_[best]) best = h;
  }
  if (score_[best] < score_[best_] - kSwitchMargin) best_ = best;
  for (std::size_t h = 0; h < engines_.size(); ++h) {
    if (!alive_flag_[h] || h == best_ || score_[h] - score_[best] <= kPruneMargin) continue;
    alive_flag_[h] = false;
    --alive_;
    engines_[h] = Engine(EngineOptions{});  // Release its history and records.
  }
  if (alive_ == 1) decided_at_ = t;
}

}  // namespace fusionmap::fusion
