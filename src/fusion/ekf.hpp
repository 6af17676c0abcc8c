#pragma once
// The extended Kalman filter core (paper eq. 1-6): predict with a motion model, correct with one
// measurement at a time. Correction uses the angle-wrapped innovation, a Mahalanobis gate and the
// Joseph-form covariance update, so P stays symmetric positive definite. Nothing non-finite gets
// in: a measurement, prediction or update that would make x or P non-finite is refused with a
// reason, and the filter keeps its last good state.
#include <vector>

#include "fusion/measurement.hpp"
#include "fusion/motion_model.hpp"

namespace fusionmap::fusion {

enum class Rejection {
  kNone,
  kGate,           ///< Mahalanobis distance above the sensor's threshold.
  kNotFinite,      ///< NaN or Inf in the value, covariance, stamp, innovation or NIS.
  kBadCovariance,  ///< R not symmetric positive definite.
  kModel,          ///< The measurement model does not apply (wrong size or kind for this state).
  kSingular,       ///< Innovation covariance S not positive definite.
  kNumerical,      ///< The prediction or update would have made x or P non-finite, P's diagonal negative,
                   ///< or the update taken x out of the model's domain (3D: pitch within 0.57 degrees of
                   ///< +-90; a prediction stops at the domain's edge instead).
  kTooOld,         ///< Older than the engine's history keeps (at or before its oldest kept time).
  kDuplicate,      ///< Same sensor, channel and stamp as a measurement already processed.
  kTimeJump,       ///< Stamp too far ahead of the filter's time (engine's max_time_jump_s).
};
const char* to_string(Rejection r);

struct CorrectResult {
  bool accepted = false;
  Rejection reason = Rejection::kNone;
  double mahalanobis = 0.0;  ///< sqrt(y^T S^-1 y), in sigmas.
  double nis = 0.0;          ///< y^T S^-1 y (chi-square with `dim` degrees of freedom when consistent).
  int dim = 0;
};

/// One predict step as the RTS smoother needs it: when it ran and the filtered state it started
/// from, with P0's lower triangle packed column by column (P0 is symmetric). The smoother
/// recomputes the prediction (x, F, P) from these and the process noise: storing three more
/// N x N matrices for every step cost more in memory traffic and page faults than recomputing.
template <int N>
struct PredictRecord {
  static constexpr int kPacked = N * (N + 1) / 2;
  double t0 = 0.0, t1 = 0.0;
  Vec<N> x0;                                  ///< Filtered state at t0 (after every correction at t0).
  Eigen::Matrix<double, kPacked, 1> P0_lower;  ///< P at t0, lower triangle by columns.

  void set_P0(const Mat<N>& P) {
    int k = 0;
    for (int c = 0; c < N; ++c)
      for (int r = c; r < N; ++r) P0_lower[k++] = P(r, c);
  }
  Mat<N> P0() const {
    Mat<N> P;
    int k = 0;
    for (int c = 0; c < N; ++c)
      for (int r = c; r < N; ++r) P(r, c) = P(c, r) = P0_lower[k++];
    return P;
  }
};

template <class Model>
class Ekf {
 public:
  static constexpr int N = Model::N;
  using State = typename Model::State;

  void reset(const Vec<N>& x, const Mat<N>& P, double t);
  /// Continuous-time process noise density; each predict adds Q * dt (robot_localization's convention).
  void set_process_noise(const Mat<N>& Q) {
    Q_ = Q;
    q_diagonal_ = Q.isDiagonal(0.0);
    q_max_ = Q.cwiseAbs().template maxCoeff<Eigen::PropagateNaN>();
  }

  /// Predicts to time t (no-op when t <= time()). Returns false, and leaves the filter as it was,
  /// when t is not finite or the prediction would make x or P non-finite.
  bool predict_to(double t);
  /// Corrects with m, which must be at time() (call predict_to(m.t) first). Gate: reject when the
  /// Mahalanobis distance exceeds `threshold_sigmas` (infinity disables the gate). A rejected
  /// measurement leaves x and P unchanged.
  CorrectResult correct(const Measurement& m, double threshold_sigmas);

  const Vec<N>& x() const { return x_; }
  const Mat<N>& P() const { return P_; }
  /// The process noise density (per second).
  const Mat<N>& Q() const { return Q_; }
  double time() const { return t_; }

  /// When set, every predict step is appended here (for smoothing).
  void record_to(std::vector<PredictRecord<N>>* rec) { record_ = rec; }

 private:
  using JacobianValues = typename Model::JacobianValues;
  /// P <- F P F^T, visiting only F's non-identity entries, whose values (F - I) J holds.
  void propagate_covariance(const JacobianValues& J);
  /// P <- F P F^T + Q dt.
  void propagate(const JacobianValues& J, double dt);
  /// The gain, state and Joseph update for an m-dimensional measurement, with fixed sizes where M
  /// is known. `selector`: H only picks state entries (direct measurements), so H P is a gather.
  /// R has been checked symmetric positive definite.
  template <int M>
  CorrectResult update(const Measurement& m, const MeasVec& y, const MeasJac<N>& H, bool selector,
                       double threshold_sigmas, CorrectResult res);

  /// The AVX2 kernels pay off for the 15-state model only: for the planar one (N = 10) the
  /// portable kernels, inlined at compile-time sizes, measured faster (BM_PlanarEkfPredictCorrect).
  static constexpr bool kUseSimd = N >= 15;

  Vec<N> x_ = Vec<N>::Zero();
  Mat<N> P_ = Mat<N>::Identity();
  Mat<N> Q_ = Mat<N>::Zero();
  bool q_diagonal_ = true;
  double q_max_ = 0.0;  ///< Largest |Q| entry (the predict's overflow bound).
  double t_ = 0.0;
  std::vector<PredictRecord<N>>* record_ = nullptr;
};

extern template class Ekf<PlanarMotionModel>;
extern template class Ekf<Full3DMotionModel>;

}  // namespace fusionmap::fusion
