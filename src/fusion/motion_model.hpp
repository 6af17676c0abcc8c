#pragma once
// Motion models: x_k = f(x_{k-1}, dt) with Jacobian F = df/dx (paper eq. 1-2).
//  - Planar: position moves by R(yaw) (v dt + a dt^2 / 2); body velocity obeys dv/dt = a - w x v
//    (the transport term of a rotating frame, which robot_localization's model leaves out), so a
//    centripetal acceleration in a turn keeps vy at zero instead of growing it.
//  - Full3D: robot_localization's omnidirectional model (v += a dt), kept as that package has it
//    so that its test results can be compared.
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
