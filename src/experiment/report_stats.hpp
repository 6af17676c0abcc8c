#pragma once
// The report's statistics over runs, computed one way throughout: a ratio is the ratio of the
// two methods' means over the runs, and its interval is a paired percentile bootstrap over the
// runs (eval/bootstrap.hpp: 10,000 resamples, 95 %, seed 1). Internal to src/experiment.
#include <string>
#include <vector>

#include "eval/bootstrap.hpp"
#include "experiment/paper_experiment.hpp"

namespace fusionmap::experiment {

/// One figure of two methods (or two variants) per run, paired: num[i] and den[i] are run i's.
struct Paired {
  std::vector<double> num, den;
  std::size_t size() const { return num.size(); }
};

/// The pairs (num(x), den(x)) over the runs x for which keep(x).
template <class Runs, class Keep, class Num, class Den>
Paired paired(const Runs& runs, Keep keep, Num num, Den den) {
  Paired p;
  for (const auto& x : runs) {
    if (!keep(x)) continue;
    p.num.push_back(num(x));
    p.den.push_back(den(x));
  }
  return p;
}

/// The ratio of the means, with its interval (no interval from fewer than 2 runs).
Interval ratio_of(const Paired& p);
/// The ratio as the report's tables print it (format_ratio), or "-" where a run's denominator is
/// 0 (e.g. a mapper that left its odometry as it was) and no ratio exists.
std::string ratio_text(const Paired& p, int digits = 1);
/// The mean of a figure over runs, with its interval.
Interval mean_of(const std::vector<double>& v);

/// Experiment 1 paired by seed: the position's standard deviation at rest, sqrt(std_x^2 +
/// std_y^2), of `method` (num: "base" or kBaseCameraEffects) against proposed (den).
Paired rest_std_pairs(const PaperResults& r, const std::string& method = "base");
/// The same of the largest jump between consecutive estimates.
Paired rest_jump_pairs(const PaperResults& r, const std::string& method = "base");
/// Experiment 2's settings in run order.
std::vector<std::string> trajectory_settings(const PaperResults& r);
/// Experiment 2 on one setting: base (num) against proposed (den) ATE.
Paired ate_pairs(const PaperResults& r, const std::string& setting);
/// The same with the base's VO at 30 Hz (the runs that have it).
Paired full_rate_ate_pairs(const PaperResults& r, const std::string& setting);

/// "above": the interval lies above x (without an interval: the estimate does); "below" likewise.
bool above(const Interval& i, double x);
bool below(const Interval& i, double x);

}  // namespace fusionmap::experiment
