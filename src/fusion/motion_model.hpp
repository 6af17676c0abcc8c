#pragma once
// Motion models: x_k = f(x_{k-1}, dt) with Jacobian F = df/dx (paper eq. 1-2).
//  - Planar: position moves by R(yaw) (v dt + a dt^2 / 2); body velocity obeys dv/dt = a - w x v
//    (the transport term of a rotating frame, which robot_localization's model leaves out), so a
//    centripetal acceleration in a turn keeps vy at zero instead of growing it.
//  - Full3D: robot_localization's omnidirectional model (v += a dt), kept as that package has it
//    so that its test results can be compared. Defined away from pitch = +-90 degrees (in_domain).
#include <array>
#include <cmath>
#include <utility>

#include "fusion/jacobian_patterns.hpp"
#include "fusion/state.hpp"

namespace fusionmap::fusion {

/// A pattern of fusion/jacobian_patterns.hpp as (row, col) pairs.
template <class Pattern>
constexpr std::array<std::pair<int, int>, Pattern::kEntries> as_pairs() {
  std::array<std::pair<int, int>, Pattern::kEntries> a{};
  for (int e = 0; e < Pattern::kEntries; ++e) a[e] = {Pattern::kRow[e], Pattern::kCol[e]};
  return a;
}

/// What every motion model shares: its state, its Jacobian pattern (fusion/jacobian_patterns.hpp),
/// and the dense F built from the pattern values that Model::predict_sparse writes.
template <class Model, class StateT, class Pattern>
struct MotionModelBase {
  using State = StateT;
  static constexpr int N = State::kDim;
  /// Entries (row, col) where F - I may be non-zero, sorted by row; every other entry of F is the
  /// identity's. The covariance propagation visits only these (tests check F against the pattern).
  using JacobianPattern = Pattern;
  static constexpr auto kJacobianPattern = as_pairs<Pattern>();
  /// Rows 0..kMovingRows-1 hold every pattern entry; F's later rows are the identity's.
  static constexpr int kMovingRows = Pattern::kMovingRows;
  static_assert(Pattern::kDim == N);
  /// F - I at kJacobianPattern's entries, in its order.
  using JacobianValues = std::array<double, Pattern::kEntries>;

  /// F = I + (the values J at the pattern's entries).
  static Mat<N> jacobian_matrix(const JacobianValues& J) {
    Mat<N> F = Mat<N>::Identity();
    for (int e = 0; e < Pattern::kEntries; ++e) F(Pattern::kRow[e], Pattern::kCol[e]) += J[e];
    return F;
  }
  /// Whether the model is defined at x (every state, unless the model says otherwise).
  static bool in_domain(const Vec<N>&) { return true; }
  /// Moves a predicted x that left the domain to its nearest edge (nothing to do by default).
  static void clamp_to_domain(Vec<N>&) {}
  /// Propagates x by dt in place and writes F (may be nullptr).
  static void predict(Vec<N>& x, double dt, Mat<N>* F) {
    if (!F) return Model::predict_sparse(x, dt, nullptr);
    JacobianValues J;
    Model::predict_sparse(x, dt, &J);
    *F = jacobian_matrix(J);
  }
};

struct PlanarMotionModel : MotionModelBase<PlanarMotionModel, PlanarState, patterns::Planar> {
  /// Propagates x by dt in place and writes F's pattern values (J may be nullptr).
  static void predict_sparse(Vec<N>& x, double dt, JacobianValues* J);
};

struct Full3DMotionModel : MotionModelBase<Full3DMotionModel, Full3DState, patterns::Full3D> {
  /// The Euler-angle rates have 1 / cos(pitch) in them (gimbal lock at +-90 degrees). The filter
  /// keeps |cos(pitch)| >= this: within about 0.57 degrees of the singularity one prediction step
  /// multiplies P by up to (w dt / cos^2 pitch)^2, and a few steps overflow it.
  static constexpr double kMinCosPitch = 0.01;
  static bool in_domain(const Vec<N>& x) {
    // |cos(pitch)| >= kMinCosPitch, without the cosine: |pitch| outside (acos(k), pi - acos(k)).
    const double a = std::abs(x[State::kPitch]);
    return a <= kMaxAbsPitchNearZero || a >= 3.141592653589793 - kMaxAbsPitchNearZero;
  }
  static constexpr double kMaxAbsPitchNearZero = 1.5607961601207294;  ///< acos(kMinCosPitch).
  /// A prediction that would carry pitch into the excluded band stops at the band's edge: the
  /// filter keeps going (a refusal would stop its clock for as long as the pitch rate points into
  /// the band). Only a vehicle that really pitches through 90 degrees meets this; it needs a
  /// quaternion model, not robot_localization's Euler angles.
  static void clamp_to_domain(Vec<N>& x) {
    if (in_domain(x)) return;
    x[State::kPitch] = std::copysign(kMaxAbsPitchNearZero, x[State::kPitch]);
  }
  static void predict_sparse(Vec<N>& x, double dt, JacobianValues* J);
};

}  // namespace fusionmap::fusion
