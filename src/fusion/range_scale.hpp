#pragma once
// The range scale estimated online, in ranges mode: every distance of an ultrasonic IPS reads
// (1 + k dT) times the true one when the air is dT warmer than when the system was installed (the
// speed of sound: 0.17 %/deg C), and the air warms and cools through a day. Each range r, as it
// left calibration.yaml's scale, is paired with the distance d that the filter's prior predicted
// for it; the scale is the weighted least-squares fit r = s d over the latest `window` pairs, with
// a prior about 1, ranges beyond `cut_sigmas` (multipath: only ever long) left out. New ranges are
// divided by it. The wheels and the IMU give the trajectory its metric shape, which keeps the
// scale observable: a filter that only had the ranges would find any scale consistent.
//
// As the range mixture does (fusion/range_mixture.hpp), the fit takes a pair only once its range
// has left the engine's history, so that a replay sees the scale the first pass saw whenever no
// refit came between, and the same input gives the same result.
#include <deque>
#include <string>

namespace fusionmap::fusion {

struct RangeScaleConfig {
  bool enabled = false;     ///< Estimate the scale online (mode ranges only).
  int window = 2000;        ///< Ranges in the fit, the latest (about 40 s of 4 beacons at 12 Hz).
  int refit_every = 100;    ///< Refit after this many new ranges.
  int min_samples = 400;    ///< No estimate before this many; until then the scale is 1.
  double prior_std = 0.01;  ///< Std of the prior about 1 (relative to calibration.yaml's ips.range_scale).
  double cut_sigmas = 5.0;  ///< Ranges whose error is beyond this many sigmas are left out of the fit.

  /// Throws ConfigError naming the key (ips.online_scale.<key>) for a value out of range.
  void check(const std::string& source) const;
};

class RangeScaleEstimator {
 public:
  /// `range_noise_m`: the configured std of one range.
  RangeScaleEstimator(const RangeScaleConfig& cfg, double range_noise_m);

  /// Measured distance / true distance, as estimated so far (1 before the first fit).
  double scale() const { return scale_; }
  /// Adds a range r (m, before this scale), the distance d the prior predicted for it and that
  /// prediction's variance s0 (H P H^T); refits when due.
  void observe(double r, double d, double s0);
  int refits() const { return refits_; }
  long used() const { return used_; }  ///< Ranges in the last fit (inside the cut).
  long held() const { return static_cast<long>(window_.size()); }  ///< Ranges in the window now.
  int min_samples() const { return cfg_.min_samples; }

 private:
  void refit();

  struct Pair {
    double r, d, s0;
  };
  RangeScaleConfig cfg_;
  double noise_var_;
  std::deque<Pair> window_;
  double scale_ = 1.0;
  int since_refit_ = 0;
  int refits_ = 0;
  long used_ = 0;
};

}  // namespace fusionmap::fusion
