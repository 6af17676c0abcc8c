#include "fusion/bag_stream.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fusionmap::fusion {

BagFusionStream::BagFusionStream(BagFusionConfig cfg) : cfg_(std::move(cfg)), health_(cfg_.health) {
  sources_ = configured_sources(cfg_);
  converters_.reserve(sources_.size());
  for (const SourceRef& ref : sources_) converters_.emplace_back(ref, cfg_, tf_);
}

void BagFusionStream::set_transform_lookup(const TransformLookup& f) {
  for (SourceConverter& c : converters_) c.set_transform_lookup(f);
}

void BagFusionStream::wait_for_mountings(double wait_s) {
  mounting_wait_s_ = wait_s;
  for (SourceConverter& c : converters_) c.wait_for_mounting(wait_s > 0);
}

std::vector<std::string> BagFusionStream::take_notices() {
  std::vector<std::string> out;
  out.swap(notices_);
  return out;
}

void BagFusionStream::add_static_transforms(const ros::TfMessage& m) {
  tf_.add_static(m);
  if (!waiting_.empty()) drain(false);
}

void BagFusionStream::push(int source, const SourceMessage& msg) {
  if (source < 0 || source >= static_cast<int>(converters_.size())) {
    throw Error("bag fusion stream: no source " + std::to_string(source));
  }
  if (waiting_.empty()) {
    try {
      fuse(source, msg);
      return;
    } catch (const MountingPending& p) {
      notices_.push_back(fmt::format("{}: frame '{}' is neither configured nor in /tf_static yet: holding the input "
                                     "(up to {} s) until it is",
                                     p.topic, p.frame, mounting_wait_s_));
    }
  }
  waiting_.push_back({source, msg.data, msg.type, msg.definition, msg.t_receipt});
  if (msg.t_receipt - waiting_.front().t_receipt > mounting_wait_s_) drain(true);
}

void BagFusionStream::drain(bool give_up) {
  if (give_up) {
    for (SourceConverter& c : converters_) c.wait_for_mounting(false);
  }
  std::size_t k = 0;
  for (; k < waiting_.size(); ++k) {
    const Held& h = waiting_[k];
    try {
      fuse(h.source, {h.data, h.type, h.definition, h.t_receipt});
    } catch (const MountingPending&) {
      break;  // Still missing: keep the rest, in order.
    } catch (const Error& e) {
      notices_.push_back(fmt::format("a held message of {} is skipped: {}", sources_[h.source].source->topic, e.what()));
    }
  }
  if (k > 0) {
    notices_.push_back(fmt::format("{} held messages fused{}", k,
                                   give_up ? ": a mounting did not arrive in time, the identity applies (see the "
                                             "mountings in the report)"
                                           : " once /tf_static placed their sensors"));
  }
  waiting_.erase(waiting_.begin(), waiting_.begin() + static_cast<std::ptrdiff_t>(k));
  if (give_up) {
    for (SourceConverter& c : converters_) c.wait_for_mounting(mounting_wait_s_ > 0);
  }
}

void BagFusionStream::fuse(int source, const SourceMessage& msg) {
  scratch_.clear();
  converters_[source].convert(msg, run_, scratch_);
  if (started()) {
    for (const Measurement& m : scratch_) push_checked(m);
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

void BagFusionStream::apply(const Measurement& m) {
  if (!started()) throw Error("the filter has not started yet: no state to set");
  const CorrectResult r = push_checked(m);
  if (r.reason == Rejection::kTooOld) {
    throw Error(fmt::format("t = {:.3f} s is older than the filter keeps (history_length {} s before {:.3f} s)", m.t,
                            cfg_.history_length, engine_->time()));
  }
  if (r.reason != Rejection::kNone) throw Error("the filter refused it");
}

void BagFusionStream::flush() {
  if (!waiting_.empty()) drain(true);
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
  for (std::size_t i = i0 + 1; i < held_.size(); ++i) push_checked(held_[i]);
  held_.clear();
  held_.shrink_to_fit();
}

CorrectResult BagFusionStream::push_checked(const Measurement& m) {
  const CorrectResult r = engine_->push(m);
  if (m.kind == MeasKind::kReset) return r;  // set_pose: no sensor's outcome.
  if (health_.after_push(engine_->time(), m.sensor, r, engine_->ekf().x(), engine_->ekf().P(), run_.health) !=
      HealthIssue::kNone) {
    notices_.push_back(fmt::format("unhealthy at t = {:.3f} s: {}", engine_->time(), health_.detail()));
  }
  return r;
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
