#pragma once
// The time-ordered fusion engine around the EKF. Measurements may be pushed in any arrival order:
// one older than the filter's time rolls the filter back to the last saved state before it and
// replays everything after it, within `history_length` seconds. Processing order is always
// (time, sensor, sequence), so any arrival order inside the window gives the same estimate.
#include <array>
#include <deque>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fusion/ekf.hpp"
#include "fusion/range_mixture.hpp"
#include "fusion/range_scale.hpp"

namespace fusionmap::fusion {

/// Counts per sensor, for reports and the diagnostics CSV.
struct SensorStats {
  std::string name;
  long accepted = 0;
  long rejected_gate = 0;
  long rejected_other = 0;   ///< Not finite, bad covariance, singular, model mismatch.
  long too_old = 0;          ///< At or before the oldest time the history keeps (arrived too late).
  long duplicate = 0;        ///< Same sensor, channel and stamp as an earlier measurement.
  long time_jump = 0;        ///< Stamp more than max_time_jump_s ahead of the filter, not confirmed.
  long bad_stamp = 0;        ///< Stamp not finite.
  long replays = 0;          ///< Late arrivals that caused a rollback.
  long forced = 0;           ///< Measurements applied without the gate to end a lock-out.
  /// Sum of NIS over the accepted measurements. Divided by nis_dof it is near 1 when the
  /// configured noise (R and Q) matches the data; the gated ones are left out, since they are the
  /// outliers the gate is there for, and a few of them would swamp the mean.
  double nis_sum = 0.0;
  long nis_count = 0;
  long nis_dof = 0;          ///< Sum of measurement dimensions over nis_count.
  double last_time = -1e300; ///< Time of its latest processed measurement.
};

struct EngineOptions {
  double history_length_s = 1.0;
  std::vector<double> rejection_threshold;  ///< Per sensor, sigmas.
  /// Per sensor: after this many consecutive gate rejections the next measurement is applied
  /// without the gate (0 = never). This ends a lock-out, where a filter that has drifted away
  /// rejects every correct measurement of the sensor that could bring it back.
  std::vector<int> max_consecutive_rejections;
  /// Per sensor: (state index, variance) pairs reset (cross terms zeroed) before a forced
  /// measurement, so that it moves those states (position, for the IPS) instead of being
  /// explained through weakly known ones (yaw, through the lever arm).
  std::vector<std::vector<std::pair<int, double>>> reset_on_force;
  std::vector<std::string> sensor_names;
  /// A measurement stamped more than this ahead of the filter's time is taken for a corrupt stamp
  /// and refused (counted as time_jump), since one bad stamp would otherwise carry the filter far
  /// into the future and make every later measurement too old. When kTimeJumpConfirmations
  /// measurements in a row are all that far ahead, the data has really jumped (a gap in the
  /// recording), and the next one is accepted. Infinity disables the check.
  double max_time_jump_s = std::numeric_limits<double>::infinity();
  /// Ranges (MeasKind::kRange) corrected through a fitted error mixture (fusion/range_mixture.hpp);
  /// `range_noise_m` is its line-of-sight start std.
  RangeMixtureConfig range_mixture;
  /// Ranges divided by a scale estimated online (fusion/range_scale.hpp), before the mixture.
  RangeScaleConfig range_scale;
  double range_noise_m = 0.05;
  /// When true the engine keeps every predict step for the RTS smoother.
  bool record_for_smoother = false;
  /// When true the engine keeps the final decision on every measurement, by sensor and sequence.
  bool record_decisions = false;
};

template <class Model>
class FusionEngine {
 public:
  static constexpr int N = Model::N;

  /// Measurements in a row beyond max_time_jump_s after which a jump is taken as real.
  static constexpr int kTimeJumpConfirmations = 3;

  explicit FusionEngine(EngineOptions opt);
  /// Starts (or restarts) the filter at t0: the state, the history, the counters and the
  /// decisions all start afresh. A measurement at exactly t0 is still accepted.
  void initialize(const Vec<N>& x0, const Mat<N>& P0, const Mat<N>& Q, double t0);

  /// Processes one measurement (in arrival order). Returns the correction result (for a late
  /// measurement, the result of its own correction during the replay).
  CorrectResult push(const Measurement& m);

  /// The estimate predicted to time t from the current filter state (the filter is not changed).
  void estimate_at(double t, Vec<N>& x, Mat<N>& P) const;
  double time() const { return ekf_.time(); }
  const Ekf<Model>& ekf() const { return ekf_; }
  const std::vector<SensorStats>& stats() const { return stats_; }
  /// Resets (MeasKind::kReset) applied so far.
  long resets() const { return resets_; }
  /// The range error mixture, when EngineOptions::range_mixture is enabled.
  const RangeMixture* range_mixture() const { return mixture_ ? &*mixture_ : nullptr; }
  /// The online range scale, when EngineOptions::range_scale is enabled.
  const RangeScaleEstimator* range_scale() const { return scale_ ? &*scale_ : nullptr; }
  /// Predict records in processing order (when recording for the smoother).
  const std::vector<PredictRecord<N>>& records() const { return records_; }
  /// Room for n predict records, so that recording never reallocates (at most one per
  /// measurement: replays rewrite records, they do not add to the final count).
  void reserve_records(std::size_t n);

  /// What the fits of the range models take from one range, once it leaves the history (NaN: nothing).
  struct RangeFit {
    double mix_y = std::numeric_limits<double>::quiet_NaN();    ///< Innovation after the scale, for the mixture.
    double s0 = 0.0;                                            ///< Its prior variance H P H^T.
    double scale_r = std::numeric_limits<double>::quiet_NaN();  ///< The range before the online scale.
    double scale_d = 0.0;                                       ///< The distance the prior predicted for it.
  };

  /// Posterior after every processed measurement still in the history (for tests).
  static constexpr int kMaxSensors = 8;
  using Counters = std::array<int, kMaxSensors>;
  struct Snapshot {
    Measurement m;
    Vec<N> x;
    Mat<N> P;
    std::size_t records = 0;
    CorrectResult result;
    Counters gated_in_a_row{};  ///< Consecutive gate rejections per sensor after this measurement.
    bool forced = false;        ///< Applied without the gate.
    RangeFit fit;  ///< For the range models' fits.
  };
  const std::deque<Snapshot>& history() const { return history_; }
  /// Final correction result of each measurement, indexed [sensor][seq] (when record_decisions).
  const std::vector<std::vector<CorrectResult>>& decisions() const { return decisions_; }

 private:
  CorrectResult process(const Measurement& m);
  /// The range divided by the online scale, then corrected with the mixture component that
  /// explains it best (the mean off, its variance as R); `fit` gets what their fits take. m
  /// itself when neither is on or the model refuses it.
  Measurement through_range_models(const Measurement& m, RangeFit& fit) const;
  /// Applies a MeasKind::kReset at m.t (after predicting to it).
  CorrectResult apply_reset(const Measurement& m);
  void count(const Measurement& m, const CorrectResult& r, int sign);
  void prune();
  /// The engine's own refusals (before the filter sees m), or kNone.
  Rejection screen(const Measurement& m);
  /// Whether a measurement with m's stream and stamp is already in the history, searching both
  /// ways from `pos` within the equal stamp.
  bool already_processed(const Measurement& m, typename std::deque<Snapshot>::const_iterator pos) const;
  CorrectResult refuse(const Measurement& m, Rejection why);
  void record_decision(const Measurement& m, const CorrectResult& r);

  EngineOptions opt_;
  Ekf<Model> ekf_;
  Vec<N> base_x_;  ///< State before the oldest snapshot in history_.
  Mat<N> base_P_;
  double base_t_ = 0.0;
  bool pruned_ = false;  ///< Something was pruned: base_t_ is then a processed stamp, itself too old.
  int jumps_in_a_row_ = 0;
  long resets_ = 0;
  std::optional<RangeMixture> mixture_;
  std::optional<RangeScaleEstimator> scale_;
  std::size_t base_records_ = 0;
  Counters base_gated_{};
  Counters gated_{};
  std::deque<Snapshot> history_;
  std::vector<SensorStats> stats_;
  std::vector<PredictRecord<N>> records_;
  std::vector<std::vector<CorrectResult>> decisions_;
};

extern template class FusionEngine<PlanarMotionModel>;
extern template class FusionEngine<Full3DMotionModel>;

}  // namespace fusionmap::fusion
