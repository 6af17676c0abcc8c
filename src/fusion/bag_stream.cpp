#include "fusion/bag_stream.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap::fusion {

BagFusionStream::BagFusionStream(BagFusionConfig cfg) : cfg_(std::move(cfg)) {
  sources_ = configured_sources(cfg_);
  converters_.reserve(sources_.size());
  for (const SourceRef& ref : sources_) converters_.emplace_back(ref, cfg_, tf_);
}

void BagFusionStream::push(int source, const SourceMessage& msg) {
  if (source < 0 || source >= static_cast<int>(converters_.size())) {
    throw Error("bag fusion stream: no source " + std::to_string(source));
  }
  scratch_.clear();
  converters_[source].convert(msg, run_, scratch_);
  if (started()) {
    for (const Measurement& m : scratch_) engine_->push(m);
    return;
  }
  for (const Measurement& m : scratch_) {
    if (std::isfinite(m.t)) {
      held_.push_back(m);
    } else {
      ++run_.unstamped_before_start;
    }
  }
  try_start(false);
}

void BagFusionStream::flush() {
  if (!started()) try_start(true);
}

void BagFusionStream::try_start(bool at_end) {
  if (held_.empty()) return;
  std::stable_sort(held_.begin(), held_.end(), process_before);
  const double span = held_.back().t - held_.front().t;
  if (!at_end && !(span >= cfg_.history_length)) return;
  const std::size_t i0 = initial_measurement(held_);
  if (i0 == held_.size()) {
    // Nothing can start the filter yet: keep only the last history_length of stamp time.
    const double keep_from = held_.back().t - cfg_.history_length;
    held_.erase(held_.begin(), std::find_if(held_.begin(), held_.end(),
                                            [&](const Measurement& m) { return m.t >= keep_from; }));
    return;
  }
  engine_ = start_bag_engine(cfg_, held_[i0]);
  for (std::size_t i = i0 + 1; i < held_.size(); ++i) engine_->push(held_[i]);
  held_.clear();
  held_.shrink_to_fit();
}

BagFusionRun BagFusionStream::summary() const {
  BagFusionRun r = run_;
  if (started()) {
    r.final_state = state();
    r.final_covariance = covariance();
    r.final_time = time();
    r.stats = engine_->stats();
  }
  return r;
}

}  // namespace fusionmap::fusion
