#pragma once
// Confidence intervals over a handful of runs (the experiments' seeds) by the percentile
// bootstrap: resample the runs with replacement, recompute the statistic, take the quantiles.
// Seeded, so the same figures give the same interval on every machine. With 5 runs the
// percentile interval is known to be too narrow (its coverage is below the nominal level); it
// is what the report can state without assuming a distribution, and the report says so.
#include <cstdint>
#include <string>
#include <vector>

namespace fusionmap {

struct BootstrapOptions {
  int resamples = 10000;  ///< Resamples drawn (each: n runs drawn with replacement).
  double level = 0.95;    ///< The interval's nominal coverage, in (0, 1).
  uint64_t seed = 1;      ///< The resampling's random stream.
};

/// A statistic and its interval. With fewer than 2 runs there is no interval: lo = hi = estimate.
struct Interval {
  double estimate = 0.0;
  double lo = 0.0, hi = 0.0;
  int n = 0;  ///< Runs it came from.
  bool has_interval() const { return n >= 2; }
  bool contains(double x) const { return lo <= x && x <= hi; }
  /// Overlaps [a, b].
  bool overlaps(double a, double b) const { return lo <= b && a <= hi; }
};

/// The mean of `v` and its percentile interval. Throws Error when `v` is empty or not finite.
Interval bootstrap_mean(const std::vector<double>& v, const BootstrapOptions& opt = {});

/// The ratio of means, sum(num) / sum(den), with a paired bootstrap: a resample draws whole runs,
/// each with its numerator and denominator together (one seed's base and proposed figures). The
/// one way every ratio of the experiments' report is computed. Throws Error when the sizes differ,
/// a value is not finite, or a denominator is not positive.
Interval bootstrap_ratio_of_means(const std::vector<double>& num, const std::vector<double>& den,
                                  const BootstrapOptions& opt = {});

/// "4.0x [2.5, 6.1]" (the interval only when there is one; `digits` after the point).
std::string format_ratio(const Interval& i, int digits = 1);

}  // namespace fusionmap
