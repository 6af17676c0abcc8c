#include "fusion/smoother.hpp"

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "core/angles.hpp"

namespace fusionmap::fusion {

namespace {

/// out = A B, column by column as sums of A's columns: fixed-size vector operations that unroll
/// and vectorise, where Eigen's product of two 10 x 10 matrices takes its general (blocked) path.
template <int N>
Mat<N> multiply(const Mat<N>& A, const Mat<N>& B) {
  Mat<N> out;
  for (int j = 0; j < N; ++j) {
    Vec<N> acc = A.col(0) * B(0, j);
    for (int k = 1; k < N; ++k) acc += A.col(k) * B(k, j);
    out.col(j) = acc;
  }
  return out;
}

/// In place: the lower triangle of S becomes its Cholesky factor L (S = L L^T). False when S is
/// not positive definite.
template <int N>
bool cholesky_lower(Mat<N>& S) {
  for (int j = 0; j < N; ++j) {
    for (int k = 0; k < j; ++k) S.col(j).tail(N - j) -= S(j, k) * S.col(k).tail(N - j);
    if (!(S(j, j) > 0.0)) return false;
    const double d = std::sqrt(S(j, j));
    S.col(j).tail(N - j) /= d;
  }
  return true;
}

/// X^T <- (L L^T)^-1 X^T for X given as Xt = X^T: with B = X^T the solve runs down B's columns as
/// row operations on X, that is whole-column operations on Xt (contiguous, vectorised).
template <int N>
void cholesky_solve_transposed(const Mat<N>& L, Mat<N>& Xt) {
  for (int i = 0; i < N; ++i) {  // L y = b.
    for (int k = 0; k < i; ++k) Xt.col(i) -= L(i, k) * Xt.col(k);
    Xt.col(i) /= L(i, i);
  }
  for (int i = N; i-- > 0;) {  // L^T x = y.
    for (int k = i + 1; k < N; ++k) Xt.col(i) -= L(k, i) * Xt.col(k);
    Xt.col(i) /= L(i, i);
  }
}

/// A record's prediction recomputed: x_k+1|k, the sparse F, F P0 and P_k+1|k = F P0 F^T + Q dt.
template <class Model>
struct Prediction {
  static constexpr int N = Model::N;
  Vec<N> x;
  typename Model::JacobianValues J;
  Mat<N> P0, FP0, P;

  Prediction(const PredictRecord<N>& r, const Mat<N>& Q) : x(r.x0), P0(r.P0()) {
    Model::predict_sparse(x, r.t1 - r.t0, &J);
    // F = I + A with A non-zero only at the model's Jacobian pattern: F P0 = P0 + A P0 and
    // (F P0) F^T = F P0 + (F P0) A^T, a few row and column operations instead of dense products.
    FP0 = P0;
    for (std::size_t e = 0; e < J.size(); ++e) {
      const auto [i, j] = Model::kJacobianPattern[e];
      FP0.row(i) += J[e] * P0.row(j);
    }
    P = FP0;
    for (std::size_t e = 0; e < J.size(); ++e) {
      const auto [i, j] = Model::kJacobianPattern[e];
      P.col(i) += J[e] * FP0.col(j);
    }
    P += Q * (r.t1 - r.t0);
    symmetrize(P);
  }
  /// F X for any X.
  Mat<N> apply_F(const Mat<N>& X) const {
    Mat<N> out = X;
    for (std::size_t e = 0; e < J.size(); ++e) {
      const auto [i, j] = Model::kJacobianPattern[e];
      out.row(i) += J[e] * X.row(j);
    }
    return out;
  }
};

/// One backward RTS step: the smoothed state at r.t0 from the smoothed state `next` at r.t1.
/// `C_out`, when given, receives the smoother gain C (for the lag-one covariance).
template <class Model>
SmoothedState<Model::N> backward_step(const PredictRecord<Model::N>& r, const Mat<Model::N>& Q,
                                      const SmoothedState<Model::N>& next, Mat<Model::N>* C_out = nullptr) {
  constexpr int N = Model::N;
  const Prediction<Model> pr(r, Q);
  // C = P0 F^T P_pred^-1 = (P_pred^-1 F P0)^T (both covariances are symmetric, P_pred positive
  // definite: P0 is, and Q is at least semi-definite): with Xt = (F P0)^T the solve leaves C itself.
  Mat<N> L = pr.P, C = pr.FP0.transpose();
  if (cholesky_lower(L)) {
    cholesky_solve_transposed(L, C);
  } else {  // Only if the filter's P lost definiteness, which its Joseph update guards against.
    C = pr.P.completeOrthogonalDecomposition().solve(pr.FP0).transpose();
  }
  Vec<N> dx = next.x - pr.x;
  for (int a : Model::State::kAngles) dx[a] = wrap_angle(dx[a]);
  SmoothedState<N> s;
  s.t = r.t0;
  s.x = r.x0 + C * dx;
  for (int a : Model::State::kAngles) s.x[a] = wrap_angle(s.x[a]);
  // P_k|N = P0 + C (P_k+1|N - P_k+1|k) C^T.
  s.P = pr.P0 + multiply<N>(multiply<N>(C, next.P - pr.P), C.transpose());
  symmetrize(s.P);
  if (C_out) *C_out = C;
  return s;
}

/// The filter's cross-covariance carried over one record: Cov(e_k+1|k+1, e_a) from
/// X = Cov(e_k|k, e_a). The prediction gives F X; every correction at t1 multiplies by
/// (I - K H) = P_k+1|k+1 P_k+1|k^-1 (exact for the optimal gain, however many corrections).
template <class Model>
Mat<Model::N> carry_cross(const PredictRecord<Model::N>& r, const Mat<Model::N>& Q, const Mat<Model::N>& P_next,
                          const Mat<Model::N>& X) {
  const Prediction<Model> pr(r, Q);
  const Mat<Model::N> FX = pr.apply_F(X);
  const Eigen::LLT<Mat<Model::N>> llt(pr.P);
  const Mat<Model::N> Z = llt.info() == Eigen::Success ? Mat<Model::N>(llt.solve(FX))
                                                       : Mat<Model::N>(pr.P.completeOrthogonalDecomposition().solve(FX));
  return multiply<Model::N>(P_next, Z);
}

/// The smoothed state s (at s.t <= t) predicted forward to t (the covariance is s's).
template <class Model>
SmoothedState<Model::N> forward_to(SmoothedState<Model::N> s, double t) {
  if (t > s.t) {
    Model::predict(s.x, t - s.t, nullptr);
    s.t = t;
  }
  return s;
}

}  // namespace

template <class Model>
std::vector<SmoothedState<Model::N>> rts_smooth(const std::vector<PredictRecord<Model::N>>& records,
                                                const Mat<Model::N>& Q, const Vec<Model::N>& x_final,
                                                const Mat<Model::N>& P_final, double t_final) {
  std::vector<SmoothedState<Model::N>> out(records.size() + 1);
  out.back() = {t_final, x_final, P_final};
  for (std::size_t i = records.size(); i-- > 0;) out[i] = backward_step<Model>(records[i], Q, out[i + 1]);
  return out;
}

template <class Model>
SmoothedState<Model::N> smoothed_at(const std::vector<SmoothedState<Model::N>>& s, double t) {
  auto it = std::upper_bound(s.begin(), s.end(), t, [](double tt, const SmoothedState<Model::N>& x) { return tt < x.t; });
  if (it != s.begin()) --it;
  return forward_to<Model>(*it, t);
}

template <class Model>
std::vector<SmoothedState<Model::N>> rts_smooth_at(const std::vector<PredictRecord<Model::N>>& records,
                                                   const Mat<Model::N>& Q, const Vec<Model::N>& x_final,
                                                   const Mat<Model::N>& P_final, double t_final,
                                                   const std::vector<double>& times,
                                                   std::vector<Mat<Model::N>>* lag_one) {
  constexpr int N = Model::N;
  std::vector<SmoothedState<N>> out(times.size());
  if (lag_one) lag_one->assign(times.size(), Mat<N>::Zero());
  SmoothedState<N> cur{t_final, x_final, P_final};
  // Lag one: Cov(e_i|N, e_j|N) = C_i C_i+1 ... C_j-1 P_j|N for the records i < j that two
  // neighbouring output times take; G is that product since the later output's record.
  Mat<N> G = Mat<N>::Identity(), P_later = P_final, C;
  bool have_later = false;
  std::size_t k = times.size();
  auto take = [&](std::size_t kk) {
    out[kk] = forward_to<Model>(cur, times[kk]);
    if (lag_one && have_later) (*lag_one)[kk + 1] = multiply<N>(G, P_later);
    G.setIdentity();
    P_later = cur.P;
    have_later = true;
  };
  // Output times at or after the final state's take it; then walk the records backwards, and each
  // time at or after a record's t0 (and before the later state's time) takes the state at t0.
  while (k > 0 && times[k - 1] >= cur.t) take(--k);
  for (std::size_t i = records.size(); i-- > 0 && k > 0;) {
    cur = backward_step<Model>(records[i], Q, cur, lag_one ? &C : nullptr);
    if (lag_one) G = multiply<N>(C, G);
    while (k > 0 && (times[k - 1] >= cur.t || i == 0)) take(--k);
  }
  while (k > 0) take(--k);  // No records at all: every time takes the final state.
  return out;
}

template <class Model>
std::vector<Mat<Model::N>> filtered_cross_covariances(const std::vector<PredictRecord<Model::N>>& records,
                                                      const Mat<Model::N>& Q, const Mat<Model::N>& P_final,
                                                      double t_final, const std::vector<double>& times,
                                                      std::vector<Mat<Model::N>>* P_at) {
  constexpr int N = Model::N;
  if (P_at) P_at->assign(times.size(), Mat<N>::Zero());
  // The filtered states in processing order: each record's start, then the final state.
  const std::size_t M = records.size();
  auto t_of = [&](std::size_t i) { return i < M ? records[i].t0 : t_final; };
  auto P_of = [&](std::size_t i) { return i < M ? records[i].P0() : P_final; };
  std::vector<Mat<N>> out(times.size(), Mat<N>::Zero());
  std::size_t i = 0;
  Mat<N> X;  // Cov(e at state i, e at the previous output's state).
  bool have = false;
  for (std::size_t k = 0; k < times.size(); ++k) {
    while (i < M && t_of(i + 1) <= times[k]) {
      if (have) X = carry_cross<Model>(records[i], Q, P_of(i + 1), X);
      ++i;
    }
    if (have) out[k] = X.transpose();
    X = P_of(i);
    if (P_at) (*P_at)[k] = X;
    have = true;
  }
  return out;
}

#define FUSIONMAP_SMOOTHER_INSTANCES(Model)                                                                        \
  template std::vector<SmoothedState<Model::N>> rts_smooth<Model>(                                              \
      const std::vector<PredictRecord<Model::N>>&, const Mat<Model::N>&, const Vec<Model::N>&,                  \
      const Mat<Model::N>&, double);                                                                            \
  template SmoothedState<Model::N> smoothed_at<Model>(const std::vector<SmoothedState<Model::N>>&, double);     \
  template std::vector<SmoothedState<Model::N>> rts_smooth_at<Model>(                                           \
      const std::vector<PredictRecord<Model::N>>&, const Mat<Model::N>&, const Vec<Model::N>&,                  \
      const Mat<Model::N>&, double, const std::vector<double>&, std::vector<Mat<Model::N>>*);               \
  template std::vector<Mat<Model::N>> filtered_cross_covariances<Model>(                                        \
      const std::vector<PredictRecord<Model::N>>&, const Mat<Model::N>&, const Mat<Model::N>&, double,          \
      const std::vector<double>&, std::vector<Mat<Model::N>>*);

FUSIONMAP_SMOOTHER_INSTANCES(PlanarMotionModel)
FUSIONMAP_SMOOTHER_INSTANCES(Full3DMotionModel)
#undef FUSIONMAP_SMOOTHER_INSTANCES

}  // namespace fusionmap::fusion
