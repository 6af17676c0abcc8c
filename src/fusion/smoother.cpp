#include "fusion/smoother.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

#include "core/angles.hpp"

namespace fusionmap::fusion {

template <class Model>
std::vector<SmoothedState<Model::N>> rts_smooth(const std::vector<PredictRecord<Model::N>>& records,
                                                const Vec<Model::N>& x_final, const Mat<Model::N>& P_final,
                                                double t_final) {
  constexpr int N = Model::N;
  std::vector<SmoothedState<N>> out(records.size() + 1);
  out.back() = {t_final, x_final, P_final};
  for (std::size_t i = records.size(); i-- > 0;) {
    const PredictRecord<N>& r = records[i];
    const SmoothedState<N>& next = out[i + 1];
    // C = P0 F^T P_pred^-1, computed as (P_pred^-1 F P0)^T since both covariances are symmetric.
    const Mat<N> C = r.P_pred.ldlt().solve(r.F * r.P0).transpose();
    Vec<N> dx = next.x - r.x_pred;
    for (int a : Model::State::kAngles) dx[a] = wrap_angle(dx[a]);
    SmoothedState<N>& s = out[i];
    s.t = r.t0;
    s.x = r.x0 + C * dx;
    for (int a : Model::State::kAngles) s.x[a] = wrap_angle(s.x[a]);
    s.P = r.P0 + C * (next.P - r.P_pred) * C.transpose();
    symmetrize(s.P);
  }
  return out;
}

template <class Model>
SmoothedState<Model::N> smoothed_at(const std::vector<SmoothedState<Model::N>>& s, double t) {
  auto it = std::upper_bound(s.begin(), s.end(), t, [](double tt, const SmoothedState<Model::N>& x) { return tt < x.t; });
  if (it != s.begin()) --it;
  SmoothedState<Model::N> r = *it;
  if (t > r.t) {
    Model::predict(r.x, t - r.t, nullptr);
    r.t = t;
  }
  return r;
}

template std::vector<SmoothedState<PlanarMotionModel::N>> rts_smooth<PlanarMotionModel>(
    const std::vector<PredictRecord<PlanarMotionModel::N>>&, const Vec<PlanarMotionModel::N>&,
    const Mat<PlanarMotionModel::N>&, double);
template std::vector<SmoothedState<Full3DMotionModel::N>> rts_smooth<Full3DMotionModel>(
    const std::vector<PredictRecord<Full3DMotionModel::N>>&, const Vec<Full3DMotionModel::N>&,
    const Mat<Full3DMotionModel::N>&, double);
template SmoothedState<PlanarMotionModel::N> smoothed_at<PlanarMotionModel>(
    const std::vector<SmoothedState<PlanarMotionModel::N>>&, double);
template SmoothedState<Full3DMotionModel::N> smoothed_at<Full3DMotionModel>(
    const std::vector<SmoothedState<Full3DMotionModel::N>>&, double);

}  // namespace fusionmap::fusion
