#pragma once
// Motion models: x_k = f(x_{k-1}, dt) with Jacobian F = df/dx (paper eq. 1-2).
//  - Planar: position moves by R(yaw) (v dt + a dt^2 / 2); body velocity obeys dv/dt = a - w x v
//    (the transport term of a rotating frame, which robot_localization's model leaves out), so a
//    centripetal acceleration in a turn keeps vy at zero instead of growing it.
//  - Full3D: robot_localization's omnidirectional model (v += a dt), kept as that package has it
//    so that its test results can be compared.
#include <array>
#include <utility>

#include "fusion/state.hpp"

namespace fusionmap::fusion {

struct PlanarMotionModel {
  using State = PlanarState;
  static constexpr int N = State::kDim;
  /// Entries (row, col) where F - I may be non-zero, sorted by row; every other entry of F is the
  /// identity's. The covariance propagation visits only these (tests check F against the pattern).
  static constexpr std::array<std::pair<int, int>, 17> kJacobianPattern{{
      {0, 2}, {0, 3}, {0, 4}, {0, 6}, {0, 7}, {1, 2}, {1, 3}, {1, 4}, {1, 6}, {1, 7},
      {2, 5}, {3, 4}, {3, 5}, {3, 6}, {4, 3}, {4, 5}, {4, 7}}};
  /// Rows 0..kMovingRows-1 hold every pattern entry; F's later rows are the identity's.
  static constexpr int kMovingRows = 5;
  /// Propagates x by dt in place and writes F (may be nullptr).
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

struct Full3DMotionModel {
  using State = Full3DState;
  static constexpr int N = State::kDim;
  static constexpr std::array<std::pair<int, int>, 43> kJacobianPattern{{
      // Position rows: orientation, velocity and acceleration columns.
      {0, 3}, {0, 4}, {0, 5}, {0, 6}, {0, 7}, {0, 8}, {0, 12}, {0, 13}, {0, 14},
      {1, 3}, {1, 4}, {1, 5}, {1, 6}, {1, 7}, {1, 8}, {1, 12}, {1, 13}, {1, 14},
      {2, 3}, {2, 4}, {2, 5}, {2, 6}, {2, 7}, {2, 8}, {2, 12}, {2, 13}, {2, 14},
      // Orientation rows: roll and pitch (through the Euler-rate matrix) and the body rates.
      {3, 3}, {3, 4}, {3, 9}, {3, 10}, {3, 11}, {4, 3}, {4, 4}, {4, 10}, {4, 11}, {5, 3}, {5, 4}, {5, 10}, {5, 11},
      // Velocity rows: accelerations.
      {6, 12}, {7, 13}, {8, 14}}};
  static constexpr int kMovingRows = 9;
  static void predict(Vec<N>& x, double dt, Mat<N>* F);
};

}  // namespace fusionmap::fusion
