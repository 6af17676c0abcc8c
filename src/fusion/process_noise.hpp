#pragma once
// Process noise derived from the data. Without a gyro the yaw-rate state follows the wheels alone,
// and a yaw-rate process noise set for a robot with a gyro (0.5 rad^2/s^3) makes the filter gate
// the wheels in every fast turn (49-73 of 233 rows in the spins of the libRSF Indoor UWB
// recording). The wheels' own yaw-rate changes say how fast the yaw rate really changes.
#include <vector>

#include "fusion/measurement.hpp"

namespace fusionmap::fusion {

/// The yaw rate's random-walk intensity (rad^2/s^3) under which 99 % of the wheels' yaw-rate
/// changes between consecutive measurements lie within 3 sigma of the prediction:
/// quantile_0.99 of (dw^2 - R_k - R_k-1) / dt, over 9. `wheels`: the sensor index; 0 when fewer
/// than 10 consecutive pairs carry a yaw rate.
double yaw_rate_noise_from_wheels(const std::vector<Measurement>& ms, int wheels);

}  // namespace fusionmap::fusion
