#pragma once
// Encoder-only dead reckoning (SENSORS.md): per interval ds = (ds_R + ds_L) / 2,
// dtheta = (ds_R - ds_L) / b, x += ds cos(theta + dtheta / 2), y += ds sin(theta + dtheta / 2).
#include <Eigen/Core>
#include <vector>

#include "io/dataset.hpp"
#include "io/trajectory.hpp"

namespace fusionmap::fusion {

/// base_link poses from wheel ticks alone, starting at (x, y, yaw) = start.
Trajectory wheel_dead_reckoning(const std::vector<WheelTicks>& ticks, const Calibration& calib,
                                const Eigen::Vector3d& start);

}  // namespace fusionmap::fusion
