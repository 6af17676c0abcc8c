#include "fusion/ekf.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <tuple>
#include <utility>

#include "core/angles.hpp"
#include "fusion/joseph.hpp"
#include "fusion/measurement_models.hpp"
#include "fusion/simd_kernels.hpp"
#include "fusion/small_linalg.hpp"

namespace fusionmap::fusion {

const char* to_string(Rejection r) {
  switch (r) {
    case Rejection::kNone: return "none";
    case Rejection::kGate: return "mahalanobis_gate";
    case Rejection::kNotFinite: return "not_finite";
    case Rejection::kBadCovariance: return "bad_covariance";
    case Rejection::kModel: return "model_mismatch";
    case Rejection::kSingular: return "singular_innovation";
    case Rejection::kNumerical: return "numerical_failure";
    case Rejection::kTooOld: return "too_old";
    case Rejection::kDuplicate: return "duplicate";
    case Rejection::kTimeJump: return "time_jump";
  }
  return "?";
}

template <class Model>
void Ekf<Model>::reset(const Vec<N>& x, const Mat<N>& P, double t) {
  x_ = x;
  P_ = P;
  t_ = t;
}

namespace {
/// x and P finite, P's diagonal not negative, and x where the model is defined: what every step
/// must leave behind.
template <class Model, int N>
bool state_usable(const Vec<N>& x, const Mat<N>& P) {
  // One sum finds any NaN or Inf (they propagate through it) at a tenth of the cost of testing
  // each entry; a sum of finite entries that overflows means entries near 1e306, refused as well.
  if (!std::isfinite(x.sum() + P.sum())) return false;
  for (int i = 0; i < N; ++i)
    if (P(i, i) < 0.0) return false;
  return Model::in_domain(x);
}

/// Every entry finite and of magnitude <= 1e100 (NaN fails the comparison).
constexpr double kBound = 1e100;
template <class M>
bool bounded(const M& A) {
  return A.cwiseAbs().template maxCoeff<Eigen::PropagateNaN>() <= kBound;  // NaN: false.
}

/// P's diagonal <= 1e100: for a positive semi-definite P, |P(i, j)| <= sqrt(P(i, i) P(j, j)), so
/// every entry is bounded too.
template <int N>
bool variances_bounded(const Mat<N>& P) {
  return P.diagonal().template maxCoeff<Eigen::PropagateNaN>() <= kBound;
}

/// R (finite already) is symmetric to rounding and positive definite. A diagonal R needs only
/// positive variances; otherwise its Cholesky factor must exist.
bool measurement_covariance_ok(const MeasMat& R) {
  const Eigen::Index m = R.rows();
  bool diagonal = true;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(R(i, i) > 0.0)) return false;
    for (Eigen::Index j = 0; j < i; ++j) {
      if (R(i, j) != R(j, i) && std::abs(R(i, j) - R(j, i)) > 1e-9 * std::sqrt(R(i, i) * R(j, j))) return false;
      diagonal = diagonal && R(i, j) == 0.0;
    }
  }
  if (diagonal) return true;
  const MeasMat R_sym = 0.5 * (R + R.transpose());
  return Eigen::LLT<MeasMat>(R_sym).info() == Eigen::Success;
}

template <std::size_t K>
constexpr bool sorted_by_row(const std::array<std::pair<int, int>, K>& pattern, int moving_rows) {
  for (std::size_t e = 0; e < K; ++e) {
    if (pattern[e].first >= moving_rows) return false;
    if (e > 0 && pattern[e].first < pattern[e - 1].first) return false;
  }
  return true;
}

/// out.col(i) = in.col(i) + sum over the pattern's row-i entries e = (i, j) of J[e] in.col(j), for
/// i < Mv, with J = F - I at the pattern. Each output column is summed in registers and stored once.
template <class Model, class In, class Out>
void add_pattern_columns(const typename Model::JacobianValues& J, const In& in, Out& out) {
  constexpr auto& pattern = Model::kJacobianPattern;
  using Col = Eigen::Matrix<double, In::RowsAtCompileTime, 1>;
  std::size_t e = 0;
  for (int i = 0; i < Model::kMovingRows; ++i) {
    Col acc = in.col(i);
    for (; e < pattern.size() && pattern[e].first == i; ++e) acc += J[e] * in.col(pattern[e].second);
    out.col(i) = acc;
  }
}

/// The same column operations as add_pattern_columns, through the AVX2 kernel, on both passes.
template <class Model>
void propagate_pattern_avx2(const typename Model::JacobianValues& J, const Mat<Model::N>& P,
                            Eigen::Matrix<double, Model::N, Model::kMovingRows>& U,
                            Eigen::Matrix<double, Model::kMovingRows, Model::kMovingRows>& Z) {
  constexpr int N = Model::N, Mv = Model::kMovingRows;
  constexpr patterns::PatternId id = Model::JacobianPattern::kId;
  simd::pattern_columns_avx2(id, P.data(), N, J.data(), U.data());
  const Eigen::Matrix<double, Mv, N> W = U.transpose();
  simd::pattern_columns_avx2(id, W.data(), Mv, J.data(), Z.data());
}
}  // namespace

template <class Model>
void Ekf<Model>::propagate_covariance(const JacobianValues& J) {
  // F = I + A, with A = J non-zero only at Model::kJacobianPattern, all in the first Mv rows ("moving"
  // rows: position, orientation, velocity). Then P' = F P F^T splits as:
  //   U = (P F^T)[:, :Mv] = P[:, :Mv] + (P A^T)[:, :Mv]   (columns >= Mv of P F^T are P's);
  //   P'[Mv:, :Mv] = U[Mv:, :]      rows >= Mv of F are the identity's, so F U keeps them;
  //   P'[Mv:, Mv:] = P[Mv:, Mv:]    untouched;
  //   P'[:Mv, :Mv] = (F U)[:Mv, :], from W = U^T by the same column operations.
  // Every operation runs down contiguous columns, and only the Mv x Mv block needs the second pass.
  constexpr int Mv = Model::kMovingRows;
  static_assert(sorted_by_row(Model::kJacobianPattern, Mv), "kJacobianPattern must be sorted by row, rows < kMovingRows");
  Eigen::Matrix<double, N, Mv> U;
  Eigen::Matrix<double, Mv, Mv> Z;
  if (kUseSimd && simd::simd_enabled()) {
    propagate_pattern_avx2<Model>(J, P_, U, Z);
  } else {
    add_pattern_columns<Model>(J, P_, U);
    const Eigen::Matrix<double, Mv, N> W = U.transpose();
    add_pattern_columns<Model>(J, W, Z);
  }
  mirror_lower(Z);
  P_.template topLeftCorner<Mv, Mv>() = Z;
  P_.template bottomLeftCorner<N - Mv, Mv>() = U.template bottomRows<N - Mv>();
  P_.template topRightCorner<Mv, N - Mv>() = U.template bottomRows<N - Mv>().transpose();
}

template <class Model>
bool Ekf<Model>::predict_to(double t) {
  if (!std::isfinite(t)) return false;
  const double dt = t - t_;
  if (!(dt > 0.0)) return true;
  const Vec<N> x_before = x_;
  JacobianValues J;
  Model::predict_sparse(x_, dt, &J);
  if (!x_.allFinite()) {  // A huge dt.
    x_ = x_before;
    return false;
  }
  Model::clamp_to_domain(x_);
  PredictRecord<N>* rec = nullptr;
  if (record_) {
    rec = &record_->emplace_back();
    rec->t0 = t_;
    rec->t1 = t;
    rec->x0 = x_before;
    rec->set_P0(P_);
  }
  Eigen::Map<const Eigen::Matrix<double, static_cast<int>(std::tuple_size_v<JacobianValues>), 1>> j(J.data());
  if (j.cwiseAbs().template maxCoeff<Eigen::PropagateNaN>() <= 1e50 && variances_bounded(P_) && q_max_ * dt <= kBound) {
    // F's entries below 1e50 and P's below 1e100: F P F^T + Q dt cannot overflow, so no copy.
    propagate(J, dt);
  } else {
    const Mat<N> P_before = P_;
    propagate(J, dt);
    if (!state_usable<Model>(x_, P_)) {
      x_ = x_before;
      P_ = P_before;
      if (rec) record_->pop_back();
      return false;
    }
  }
  t_ = t;
  return true;
}

template <class Model>
void Ekf<Model>::propagate(const JacobianValues& J, double dt) {
  propagate_covariance(J);
  if (q_diagonal_) {
    P_.diagonal() += Q_.diagonal() * dt;
  } else {
    P_ += Q_ * dt;
  }
}

template <class Model>
CorrectResult Ekf<Model>::correct(const Measurement& m, double threshold_sigmas) {
  CorrectResult res;
  const int dim = static_cast<int>(m.z.size());
  res.dim = dim;
  if (m.R.rows() != dim || m.R.cols() != dim || dim < 1 || dim > kMaxMeasDim) {
    res.reason = Rejection::kModel;
    return res;
  }
  if (!m.z.allFinite() || !m.R.allFinite()) {
    res.reason = Rejection::kNotFinite;
    return res;
  }
  if (!measurement_covariance_ok(m.R)) {
    res.reason = Rejection::kBadCovariance;
    return res;
  }
  MeasVec z_pred;
  MeasJac<N> H;
  std::array<bool, kMaxMeasDim> angle;
  if (!linearize<State>(m, x_, z_pred, H, angle)) {
    res.reason = Rejection::kModel;
    return res;
  }
  MeasVec y = m.z - z_pred;
  for (int i = 0; i < dim; ++i)
    if (angle[i]) y[i] = wrap_angle(y[i]);
  // H only picks state entries (direct measurements): the update gathers rows instead of multiplying.
  const bool selector =
      m.kind == MeasKind::kDirect || (m.kind == MeasKind::kWheelTwist && State::kWheelSlipIndex < 0);
  switch (dim) {
    case 1: return update<1>(m, y, H, selector, threshold_sigmas, res);
    case 2: return update<2>(m, y, H, selector, threshold_sigmas, res);
    case 3: return update<3>(m, y, H, selector, threshold_sigmas, res);
    case 4: return update<4>(m, y, H, selector, threshold_sigmas, res);
    case 6: return update<6>(m, y, H, selector, threshold_sigmas, res);
    default: return update<Eigen::Dynamic>(m, y, H, selector, threshold_sigmas, res);
  }
}

template <class Model>
template <int M>
CorrectResult Ekf<Model>::update(const Measurement& m, const MeasVec& y_in, const MeasJac<N>& H_in, bool selector,
                                 double threshold_sigmas, CorrectResult res) {
  constexpr int kMax = M == Eigen::Dynamic ? kMaxMeasDim : M;
  using VecM = Eigen::Matrix<double, M, 1, 0, kMax, 1>;
  using MatM = Eigen::Matrix<double, M, M, 0, kMax, kMax>;
  using MatMN = Eigen::Matrix<double, M, N, M == 1 ? Eigen::RowMajor : Eigen::ColMajor, kMax, N>;
  using MatNM = Eigen::Matrix<double, N, M, 0, N, kMax>;
  const int dim = static_cast<int>(y_in.size());
  const VecM y = y_in;
  MatM R = m.R;
  if (R != R.transpose()) R = 0.5 * (m.R + m.R.transpose());  // Symmetric to rounding already (checked).
  // G = P H^T (columns of P for direct measurements), S = H G + R, K = G S^-1.
  MatNM G(N, dim);
  MatM S = MatM::Zero(dim, dim);
  if (selector) {
    for (int j = 0; j < dim; ++j) G.col(j) = P_.col(m.index[j]);
    for (int j = 0; j < dim; ++j)
      for (int i = 0; i < dim; ++i) S(i, j) = G(m.index[i], j);
  } else {
    const MatMN H = H_in;
    G.noalias() = P_.lazyProduct(H.transpose());
    S.noalias() = H.lazyProduct(G);
  }
  const MatM S0 = S;  // H P H^T, before R: the Joseph update adds R on its own (fusion/joseph.hpp).
  S += R;
  MatM S_inv(dim, dim);
  if (!invert_spd(S, S_inv)) {
    res.reason = Rejection::kSingular;
    return res;
  }
  res.nis = y.dot(S_inv.lazyProduct(y));
  if (!std::isfinite(res.nis)) {
    res.reason = Rejection::kNotFinite;
    return res;
  }
  res.mahalanobis = std::sqrt(std::max(res.nis, 0.0));
  if (res.mahalanobis > threshold_sigmas) {
    res.reason = Rejection::kGate;
    return res;
  }
  if (const double w = robust_weight(m.loss, m.loss_scale, res.mahalanobis); w < 1.0) {
    // Robust loss (measurement.hpp): the update as if R were R / w.
    R /= w;
    S = S0 + R;
    if (!invert_spd(S, S_inv)) {
      res.reason = Rejection::kSingular;
      return res;
    }
  }
  // The gain, the new state and the Joseph factors first, into temporaries; P changes last.
  const bool two_steps = !one_step_is_exact_enough(S0, R);
  const MatM& Sx = two_steps ? S0 : S;  // fusion/joseph.hpp: E = G - K Sx / 2.
  MatM L;
  if (two_steps) L = cholesky_factor(R);
  Vec<N> x_new = x_;
  MatNM K(N, dim), E(N, dim), U(N, dim);
  if (!(kUseSimd && simd::simd_enabled() &&
        simd::gain_update_avx2(G.data(), Sx.data(), two_steps ? L.data() : nullptr, S_inv.data(), y.data(), N, dim,
                               K.data(), E.data(), U.data(), x_new.data()))) {
    K.noalias() = G.lazyProduct(S_inv);
    x_new.noalias() += K.lazyProduct(y);
    E = G - 0.5 * K.lazyProduct(Sx);
    if (two_steps) U = K.lazyProduct(L);
  }
  if (!x_new.allFinite() || !Model::in_domain(x_new)) {
    res.reason = Rejection::kNumerical;
    return res;
  }
  if (bounded(K) && bounded(E) && (!two_steps || bounded(U)) && variances_bounded(P_)) {
    // Every term is below 1e100 (P's entries by its diagonal), so P cannot overflow: no copy.
    joseph_apply<N, M, kMax>(P_, K, E, U, two_steps);
  } else {  // Values this large are a failure on their way: keep P to restore.
    const Mat<N> P_before = P_;
    joseph_apply<N, M, kMax>(P_, K, E, U, two_steps);
    if (!state_usable<Model>(x_new, P_)) {
      P_ = P_before;
      res.reason = Rejection::kNumerical;
      return res;
    }
  }
  x_ = x_new;
  for (int a : State::kAngles) x_[a] = wrap_angle(x_[a]);
  res.accepted = true;
  return res;
}

template class Ekf<PlanarMotionModel>;
template class Ekf<Full3DMotionModel>;

}  // namespace fusionmap::fusion
