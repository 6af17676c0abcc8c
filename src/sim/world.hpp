#pragma once
// The simulated room: a box with the IPS beacons high on its walls. The map frame's origin is
// the room's floor corner, x along the longer wall, z up.
#include <Eigen/Core>
#include <vector>

#include "io/calibration.hpp"

namespace fusionmap {

struct WorldOptions {
  Eigen::Vector3d room_size_m{6.0, 5.0, 2.8};  ///< Room extent along x, y, z, m.
  /// The stationary beacons, high on the walls near the corners (heights differ a little, as
  /// they do when fitted by hand).
  std::vector<Beacon> beacons{{1, {0.05, 0.10, 2.50}},
                              {2, {5.95, 0.20, 2.45}},
                              {3, {5.90, 4.95, 2.55}},
                              {4, {0.10, 4.90, 2.40}}};
};

}  // namespace fusionmap
