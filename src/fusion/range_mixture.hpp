#pragma once
// A two-component Gaussian mixture for range errors, fitted online by expectation-maximisation:
// line-of-sight ranges (a small spread round a mean that takes up a constant offset such as an
// uncalibrated antenna delay) and non-line-of-sight ones (a larger, positive mean and a wide
// spread). Each range is corrected with the component that explains its innovation best (a
// max-mixture, as robust factor-graph SLAM does): its mean taken off the range, its variance as R.
// The mixture is refitted from the innovations of the ranges that have left the engine's history
// (they can no longer be replayed), so a late measurement's replay sees the same parameters as
// the first pass did whenever no refit came between, and the same input gives the same result.
#include <array>
#include <deque>
#include <string>

namespace fusionmap::fusion {

struct RangeMixtureConfig {
  bool enabled = false;         ///< Fit and use the mixture (mode ranges only).
  int window = 400;             ///< Innovations the fit uses (the latest ones).
  int refit_every = 50;         ///< Refit after this many new innovations.
  int min_samples = 100;        ///< No refit before this many; until then the start values hold.
  double nlos_mean_m = 0.3;     ///< Start value of the NLOS component's mean, m.
  double nlos_std_m = 0.3;      ///< Start value of the NLOS component's std, m.
  double nlos_weight = 0.2;     ///< Start value of the NLOS component's weight.

  /// Throws ConfigError naming the key (ips.mixture.<key>) for a value out of range.
  void check(const std::string& source) const;
};

class RangeMixture {
 public:
  struct Component {
    double weight = 0.5, mean = 0.0, var = 1.0;
  };
  /// `los_std_m`: the configured range noise, the LOS component's start std and (a quarter of it
  /// squared) its variance floor.
  RangeMixture(const RangeMixtureConfig& cfg, double los_std_m);

  /// The component that best explains innovation y with prior variance s0 (H P H^T): index 0 is
  /// LOS, 1 NLOS.
  int choose(double y, double s0) const;
  const Component& component(int k) const { return c_[k]; }
  /// Adds an innovation (with its prior variance s0) to the fit window; refits when due.
  void observe(double y, double s0);
  int refits() const { return refits_; }

 private:
  void refit();

  RangeMixtureConfig cfg_;
  double var_floor_;
  std::array<Component, 2> c_;
  std::deque<std::pair<double, double>> window_;  ///< (y, s0).
  int since_refit_ = 0;
  int refits_ = 0;
};

}  // namespace fusionmap::fusion
