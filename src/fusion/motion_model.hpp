#pragma once
// Motion models: x_k = f(x_{k-1}, dt) with Jacobian F = df/dx (paper eq. 1-2).
//  - Planar: position moves by R(yaw) (v dt + a dt^2 / 2); body velocity obeys dv/dt = a - w x v
//    (the transport term of a rotating frame, which robot_localization's model leaves out), so a
//    centripetal acceleration in a turn keeps vy at zero instead of growing it.
//  - Full3D: robot_localization's omnidirectional model (v += a dt), kept as that package has it
//    so that its test results can be compared.
#include <array>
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

struct PlanarMotionModel {
  using State = PlanarState;
  static constexpr int N = State::kDim;
  /// Entries (row, col) where F - I may be non-zero, sorted by row; every other entry of F is the
  /// identity's. The covariance propagation visits only these (tests check F against the pattern).
  using JacobianPattern = patterns::Planar;
  static constexpr auto kJacobianPattern = as_pairs<JacobianPattern>();
  /// Rows 0..kMovingRows-1 hold every pattern entry; F's later rows are the identity's.
  static constexpr int kMovingRows = patterns::Planar::kMovingRows;
  static_assert(patterns::Planar::kDim == N);
  /// F - I at kJacobianPattern's entries, in its order.
  using JacobianValues = std::array<double, kJacobianPattern.size()>;
  /// Propagates x by dt in place and writes F's pattern values (J may be nullptr).
  static void predict_sparse(Vec<N>& x, double dt, JacobianValues* J);
  /// Propagates x by dt in place and writes F (may be nullptr).
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

struct Full3DMotionModel {
  using State = Full3DState;
  static constexpr int N = State::kDim;
  using JacobianPattern = patterns::Full3D;
  static constexpr auto kJacobianPattern = as_pairs<JacobianPattern>();
  static constexpr int kMovingRows = patterns::Full3D::kMovingRows;
  static_assert(patterns::Full3D::kDim == N);
  using JacobianValues = std::array<double, kJacobianPattern.size()>;
  static void predict_sparse(Vec<N>& x, double dt, JacobianValues* J);
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

/// F = I + (the pattern values J at the pattern's entries).
template <class Model>
Mat<Model::N> jacobian_matrix(const typename Model::JacobianValues& J) {
  Mat<Model::N> F = Mat<Model::N>::Identity();
  for (std::size_t e = 0; e < J.size(); ++e) F(Model::kJacobianPattern[e].first, Model::kJacobianPattern[e].second) += J[e];
  return F;
}

}  // namespace fusionmap::fusion
