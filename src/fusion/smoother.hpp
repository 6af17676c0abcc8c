#pragma once
// Rauch-Tung-Striebel smoother over the filter's predict records:
//   C_k = P_k|k F_k^T P_k+1|k^-1
//   x_k|N = x_k|k + C_k (x_k+1|N - x_k+1|k),   P_k|N = P_k|k + C_k (P_k+1|N - P_k+1|k) C_k^T
// A record holds only x_k|k and P_k|k; the prediction x_k+1|k, F_k and P_k+1|k = F P F^T + Q dt
// is recomputed here from them and the filter's process noise Q.
#include <vector>

#include "fusion/ekf.hpp"

namespace fusionmap::fusion {

template <int N>
struct SmoothedState {
  double t = 0.0;
  Vec<N> x;
  Mat<N> P;
};

/// Smoothed states at each record's t0, plus the final filtered state at the end. `Q` is the
/// filter's process noise density.
template <class Model>
std::vector<SmoothedState<Model::N>> rts_smooth(const std::vector<PredictRecord<Model::N>>& records,
                                                const Mat<Model::N>& Q, const Vec<Model::N>& x_final,
                                                const Mat<Model::N>& P_final, double t_final);

/// The smoothed estimate at time t: the smoothed state before t, predicted forward to t.
template <class Model>
SmoothedState<Model::N> smoothed_at(const std::vector<SmoothedState<Model::N>>& s, double t);

/// smoothed_at(rts_smooth(...), t) for every t of `times` (ascending), in one backward pass that
/// keeps only the states asked for: memory O(times), not O(records). `lag_one`, when given,
/// receives the smoothed cross-covariances of neighbouring times: entry k (k >= 1) is
/// Cov(e_k-1|N, e_k|N), earlier state's error first; entry 0 is zero.
template <class Model>
std::vector<SmoothedState<Model::N>> rts_smooth_at(const std::vector<PredictRecord<Model::N>>& records,
                                                   const Mat<Model::N>& Q, const Vec<Model::N>& x_final,
                                                   const Mat<Model::N>& P_final, double t_final,
                                                   const std::vector<double>& times,
                                                   std::vector<Mat<Model::N>>* lag_one = nullptr);

/// The filter's own (causal) cross-covariances of neighbouring output times, from its predict
/// records in processing order: entry k (k >= 1) is Cov(e_k-1|k-1, e_k|k), the filtered errors at
/// times[k-1] and times[k], earlier first; entry 0 is zero. Each time takes the filtered state
/// of the last record starting at or before it (the few ms of prediction after it are left out);
/// `P_at`, when given, receives that state's covariance for each time, the one the
/// cross-covariances go with.
template <class Model>
std::vector<Mat<Model::N>> filtered_cross_covariances(const std::vector<PredictRecord<Model::N>>& records,
                                                      const Mat<Model::N>& Q, const Mat<Model::N>& P_final,
                                                      double t_final, const std::vector<double>& times,
                                                      std::vector<Mat<Model::N>>* P_at = nullptr);

}  // namespace fusionmap::fusion
