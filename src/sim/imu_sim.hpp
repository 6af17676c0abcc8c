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
  /// Scale and axis errors of an uncalibrated MEMS part (each sensor reads M v, M = I + diag(scale)
  /// + off-diagonal misalignment), drawn once per run: std of each scale factor and of each
  /// off-diagonal entry (as an angle).
  double gyro_scale_error_std = 0.005;
  double gyro_misalignment_std_deg = 0.2;
  double accel_scale_error_std = 0.005;
  double accel_misalignment_std_deg = 0.2;
  /// Each sample is stamped on arrival at the host, this much after its sampling instant (uniform
  /// in [min, max], per sample, unreported), s.
  double stamp_delay_min_s = 0.0005;
  double stamp_delay_max_s = 0.0025;

  void validate(const std::string& where) const;
};

/// I + diag(scale errors) + off-diagonal misalignment, drawn from `rng` with the given stds.
Eigen::Matrix3d imu_error_matrix(double scale_std, double misalignment_std_deg, Rng& rng);

std::vector<ImuSample> simulate_imu(const ImuSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                    Rng& rng);

}  // namespace fusionmap
