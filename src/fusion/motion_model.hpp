#pragma once
// Motion models: x_k = f(x_{k-1}, dt) with Jacobian F = df/dx (paper eq. 1-2). Constant body-frame
// velocity and acceleration between updates, as robot_localization's omnidirectional model.
#include "fusion/state.hpp"

namespace fusionmap::fusion {

struct PlanarMotionModel {
  using State = PlanarState;
  static constexpr int N = State::kDim;
  /// Propagates x by dt in place and writes F (may be nullptr).
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

struct Full3DMotionModel {
  using State = Full3DState;
  static constexpr int N = State::kDim;
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

}  // namespace fusionmap::fusion
