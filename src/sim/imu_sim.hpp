#pragma once
// D435i IMU (BMI055) simulator: gyro and accelerometer as separate, unsynchronised streams in
// the IMU's optical frame, at the configured extrinsic. Noise densities are continuous-time;
// the discrete std is density * sqrt(rate). Biases start at a constant and random-walk.
#include <vector>

#include "core/rng.hpp"
#include "io/dataset.hpp"
#include "sim/trajectory.hpp"

namespace fusionmap {

struct ImuSimOptions {
  double gyro_rate_hz = 200.0;     ///< Gyro rate (BMI055 in the D435i: 200 or 400), Hz.
  double accel_rate_hz = 250.0;    ///< Accelerometer rate (62.5 or 250), Hz.
  double accel_time_offset_s = 0.0013;  ///< Phase of the accel clock against the gyro's, s.
  double gyro_noise_density = 5.0e-4;   ///< rad/s/sqrt(Hz).
  double gyro_bias_rw = 2.0e-5;         ///< Gyro bias random walk, rad/s^2/sqrt(Hz).
  Eigen::Vector3d gyro_bias{-0.0025, 0.0003, -0.0028};  ///< Initial gyro bias, rad/s (SENSORS.md unit).
  double accel_noise_density = 2.0e-3;  ///< m/s^2/sqrt(Hz).
  double accel_bias_rw = 1.0e-4;        ///< Accel bias random walk, m/s^3/sqrt(Hz).
  Eigen::Vector3d accel_bias{0.03, -0.08, 0.10};  ///< Initial accelerometer bias, m/s^2.

  void validate(const std::string& where) const;
};

std::vector<ImuSample> simulate_imu(const ImuSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                    Rng& rng);

}  // namespace fusionmap
