#include "fusion/engine.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "fusion/measurement_models.hpp"

namespace fusionmap::fusion {

template <class Model>
FusionEngine<Model>::FusionEngine(EngineOptions opt) : opt_(std::move(opt)) {
  if (opt_.sensor_names.size() > static_cast<std::size_t>(kMaxSensors)) throw std::invalid_argument("too many sensors");
  stats_.resize(opt_.sensor_names.size());
  opt_.max_consecutive_rejections.resize(stats_.size(), 0);
  opt_.reset_on_force.resize(stats_.size());
  if (opt_.record_decisions) decisions_.resize(stats_.size());
  for (std::size_t i = 0; i < stats_.size(); ++i) stats_[i].name = opt_.sensor_names[i];
  opt_.rejection_threshold.resize(stats_.size(), kNoGate);
  if (opt_.range_mixture.enabled) mixture_.emplace(opt_.range_mixture, opt_.range_noise_m);
  if (opt_.range_scale.enabled) scale_.emplace(opt_.range_scale, opt_.range_noise_m);
}

template <class Model>
void FusionEngine<Model>::initialize(const Vec<N>& x0, const Mat<N>& P0, const Mat<N>& Q, double t0) {
  ekf_.reset(x0, P0, t0);
  ekf_.set_process_noise(Q);
  ekf_.record_to(opt_.record_for_smoother ? &records_ : nullptr);
  base_x_ = x0;
  base_P_ = P0;
  base_t_ = t0;
  pruned_ = false;
  jumps_in_a_row_ = 0;
  resets_ = 0;
  if (opt_.range_mixture.enabled) mixture_.emplace(opt_.range_mixture, opt_.range_noise_m);
  if (opt_.range_scale.enabled) scale_.emplace(opt_.range_scale, opt_.range_noise_m);
  base_records_ = 0;
  base_gated_.fill(0);
  gated_.fill(0);
  history_.clear();
  records_.clear();
  for (SensorStats& s : stats_) s = SensorStats{.name = s.name};
  for (auto& d : decisions_) d.clear();
}

template <class Model>
void FusionEngine<Model>::count(const Measurement& m, const CorrectResult& r, int sign) {
  if (m.kind == MeasKind::kReset) {
    resets_ += sign;
    return;
  }
  SensorStats& s = stats_[m.sensor];
  if (r.accepted) {
    s.accepted += sign;
  } else if (r.reason == Rejection::kGate) {
    s.rejected_gate += sign;
  } else {
    s.rejected_other += sign;
  }
  if (r.accepted) {
    s.nis_sum += sign * r.nis;
    s.nis_count += sign;
    s.nis_dof += sign * r.dim;
  }
}

template <class Model>
CorrectResult FusionEngine<Model>::process(const Measurement& m) {
  // Pointed here at every step rather than once, so that a copied or moved engine records into
  // its own records_ (the filter holds a plain pointer).
  ekf_.record_to(opt_.record_for_smoother ? &records_ : nullptr);
  if (m.kind == MeasKind::kReset) return apply_reset(m);
  if (!ekf_.predict_to(m.t)) {
    // The prediction to m.t would make the state non-finite (a huge step, or a model singularity):
    // m is refused and the filter stays where it was.
    CorrectResult r;
    r.dim = static_cast<int>(m.z.size());
    r.reason = Rejection::kNumerical;
    count(m, r, +1);
    history_.push_back({m, ekf_.x(), ekf_.P(), records_.size(), r, gated_, false});
    if (opt_.record_decisions) record_decision(m, r);
    return r;
  }
  const int limit = opt_.max_consecutive_rejections[m.sensor];
  const bool force = limit > 0 && gated_[m.sensor] >= limit;
  if (force && !opt_.reset_on_force[m.sensor].empty()) {
    Mat<N> P = ekf_.P();
    for (const auto& [i, var] : opt_.reset_on_force[m.sensor]) {
      P.row(i).setZero();
      P.col(i).setZero();
      P(i, i) = var;
    }
    ekf_.reset(ekf_.x(), P, ekf_.time());
  }
  RangeFit fit;
  const double gate =
      force ? kNoGate : (std::isnan(m.rejection_threshold) ? opt_.rejection_threshold[m.sensor] : m.rejection_threshold);
  const CorrectResult r = (mixture_ || scale_) && m.kind == MeasKind::kRange
                              ? ekf_.correct(through_range_models(m, fit), gate)
                              : ekf_.correct(m, gate);
  gated_[m.sensor] = r.reason == Rejection::kGate ? gated_[m.sensor] + 1 : (r.accepted ? 0 : gated_[m.sensor]);
  count(m, r, +1);
  SensorStats& s = stats_[m.sensor];
  s.last_time = std::max(s.last_time, m.t);
  if (force) ++s.forced;
  history_.push_back({m, ekf_.x(), ekf_.P(), records_.size(), r, gated_, force, fit});
  if (opt_.record_decisions) record_decision(m, r);
  return r;
}

template <class Model>
Measurement FusionEngine<Model>::through_range_models(const Measurement& m, RangeFit& fit) const {
  MeasVec z_pred;
  MeasJac<N> H;
  std::array<bool, kMaxMeasDim> angle;
  if (!linearize<typename Model::State>(m, ekf_.x(), z_pred, H, angle)) return m;  // The EKF refuses it.
  fit.s0 = (H * ekf_.P() * H.transpose())(0, 0);
  Measurement out = m;
  if (scale_) {
    fit.scale_r = m.z[0];
    fit.scale_d = z_pred[0];
    out.z[0] /= scale_->scale();
  }
  if (mixture_) {
    fit.mix_y = out.z[0] - z_pred[0];
    const RangeMixture::Component& c = mixture_->component(mixture_->choose(fit.mix_y, fit.s0));
    out.z[0] -= c.mean;
    out.R(0, 0) = c.var;
  }
  return out;
}

template <class Model>
CorrectResult FusionEngine<Model>::apply_reset(const Measurement& m) {
  CorrectResult r;
  r.dim = static_cast<int>(m.z.size());
  ekf_.predict_to(m.t);  // When it fails the filter stays at its time: the reset still applies there.
  Vec<N> x = ekf_.x();
  Mat<N> P = ekf_.P();
  for (int j = 0; j < r.dim; ++j) {
    const int i = m.index[j];
    if (i < 0 || i >= N || !(m.R(j, j) > 0) || !std::isfinite(m.R(j, j))) {
      r.reason = Rejection::kModel;
      history_.push_back({m, ekf_.x(), ekf_.P(), records_.size(), r, gated_, false});
      return r;
    }
    if (std::isfinite(m.z[j])) x[i] = m.z[j];
    P.row(i).setZero();
    P.col(i).setZero();
    P(i, i) = m.R(j, j);
  }
  ekf_.reset(x, P, ekf_.time());
  r.accepted = true;
  count(m, r, +1);
  history_.push_back({m, ekf_.x(), ekf_.P(), records_.size(), r, gated_, false});
  return r;
}

template <class Model>
void FusionEngine<Model>::record_decision(const Measurement& m, const CorrectResult& r) {
  auto& d = decisions_[m.sensor];
  if (d.size() <= m.seq) d.resize(m.seq + 1);
  d[m.seq] = r;  // A replay overwrites: the last write is the final decision.
}

template <class Model>
CorrectResult FusionEngine<Model>::refuse(const Measurement& m, Rejection why) {
  CorrectResult r;
  r.reason = why;
  r.dim = static_cast<int>(m.z.size());
  if (m.kind == MeasKind::kReset) return r;  // Not a sensor's: no sensor counts it.
  SensorStats& s = stats_[m.sensor];
  switch (why) {
    case Rejection::kTooOld: ++s.too_old; break;
    case Rejection::kDuplicate: ++s.duplicate; break;
    case Rejection::kTimeJump: ++s.time_jump; break;
    default: ++s.bad_stamp; break;
  }
  if (opt_.record_decisions) record_decision(m, r);
  return r;
}

template <class Model>
Rejection FusionEngine<Model>::screen(const Measurement& m) {
  if (!std::isfinite(m.t)) return Rejection::kNotFinite;
  // Once something is pruned, base_t_ is the stamp of a measurement already folded into the base
  // state: one at that stamp can be neither placed before it nor told apart from a re-sent copy.
  if (m.t < base_t_ || (pruned_ && m.t <= base_t_)) return Rejection::kTooOld;
  if (m.t - ekf_.time() > opt_.max_time_jump_s) {
    if (++jumps_in_a_row_ <= kTimeJumpConfirmations) return Rejection::kTimeJump;
  }
  jumps_in_a_row_ = 0;
  return Rejection::kNone;
}

template <class Model>
bool FusionEngine<Model>::already_processed(const Measurement& m,
                                            typename std::deque<Snapshot>::const_iterator pos) const {
  for (auto j = pos; j != history_.end() && j->m.t == m.t; ++j)
    if (same_stamp(j->m, m)) return true;
  for (auto j = pos; j != history_.begin();) {
    --j;
    if (j->m.t != m.t) break;
    if (same_stamp(j->m, m)) return true;
  }
  return false;
}

template <class Model>
CorrectResult FusionEngine<Model>::push(const Measurement& m) {
  stats_.at(m.sensor);  // Throws for a sensor index the engine was not configured with.
  if (const Rejection why = screen(m); why != Rejection::kNone) return refuse(m, why);
  if (history_.empty() || process_before(history_.back().m, m)) {
    if (already_processed(m, history_.end())) return refuse(m, Rejection::kDuplicate);
    const CorrectResult r = process(m);
    prune();
    return r;
  }
  // Late: find where m belongs, restore the state just before it and replay what follows.
  const auto it = std::upper_bound(history_.begin(), history_.end(), m,
                                   [](const Measurement& a, const Snapshot& b) { return process_before(a, b.m); });
  if (already_processed(m, it)) return refuse(m, Rejection::kDuplicate);
  SensorStats& s = stats_[m.sensor];
  ++s.replays;
  const std::size_t keep = static_cast<std::size_t>(it - history_.begin());
  std::vector<Measurement> replay;
  replay.reserve(history_.size() - keep);
  for (std::size_t j = keep; j < history_.size(); ++j) {
    replay.push_back(history_[j].m);
    count(history_[j].m, history_[j].result, -1);
    if (history_[j].forced) --stats_[history_[j].m.sensor].forced;
  }
  if (keep == 0) {
    ekf_.reset(base_x_, base_P_, base_t_);
    records_.resize(base_records_);
    gated_ = base_gated_;
  } else {
    const Snapshot& sn = history_[keep - 1];
    ekf_.reset(sn.x, sn.P, sn.m.t);
    records_.resize(sn.records);
    gated_ = sn.gated_in_a_row;
  }
  history_.resize(keep);
  const CorrectResult r = process(m);
  for (const Measurement& later : replay) process(later);
  prune();
  return r;
}

template <class Model>
void FusionEngine<Model>::reserve_records(std::size_t n) {
  records_.reserve(n);
}

template <class Model>
void FusionEngine<Model>::prune() {
  const double horizon = ekf_.time() - opt_.history_length_s;
  while (history_.size() > 1 && history_.front().m.t < horizon) {
    base_x_ = history_.front().x;
    base_P_ = history_.front().P;
    base_t_ = history_.front().m.t;
    base_records_ = history_.front().records;
    base_gated_ = history_.front().gated_in_a_row;
    const RangeFit& fit = history_.front().fit;
    if (mixture_ && std::isfinite(fit.mix_y)) mixture_->observe(fit.mix_y, fit.s0);
    if (scale_ && std::isfinite(fit.scale_r)) scale_->observe(fit.scale_r, fit.scale_d, fit.s0);
    pruned_ = true;
    history_.pop_front();
  }
}

template <class Model>
void FusionEngine<Model>::estimate_at(double t, Vec<N>& x, Mat<N>& P) const {
  Ekf<Model> copy = ekf_;
  copy.record_to(nullptr);
  copy.predict_to(t);
  x = copy.x();
  P = copy.P();
}

template class FusionEngine<PlanarMotionModel>;
template class FusionEngine<Full3DMotionModel>;

}  // namespace fusionmap::fusion
