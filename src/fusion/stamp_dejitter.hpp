#pragma once
// Sampling instants of a fixed-rate stream, recovered from the host's arrival stamps. A robot's
// controller samples its encoders on a steady clock, but the host stamps each sample when it
// arrives, a varying few milliseconds later (serial buffering, scheduling). Differencing the
// arrival stamps then turns that jitter into speed noise: 2.5 ms on a 20 ms interval is 12 %.
//
// The period is the median of the stamp differences; each sample is then placed at
//   t_k = min(arrival_k, t_k-1 + n_k T (1 + kCatchUp)),  n_k = max(1, round((arrival_k - arrival_k-1) / T)),
// the lower envelope of the arrivals: a sample can never have been taken after it arrived, and
// the clock advances by whole periods (n_k > 1 across dropped samples). The small over-estimate
// of the period lets the envelope follow the samples that arrive fastest, so the estimate stays
// within about the smallest delay of the true instants. Causal: t_k uses only arrivals up to k.
#include <vector>

namespace fusionmap::fusion {

struct DejitteredStamps {
  std::vector<double> t;   ///< Estimated sampling instants, one per arrival stamp.
  double period_s = 0.0;   ///< The median stamp difference (0 when there were too few samples).
};

/// The arrival stamps must increase. With fewer than kMinSamples stamps they are returned as is.
DejitteredStamps dejitter_stamps(const std::vector<double>& arrival);

inline constexpr int kDejitterMinSamples = 10;

}  // namespace fusionmap::fusion
