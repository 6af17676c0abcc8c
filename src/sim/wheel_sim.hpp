#pragma once
// Wheel encoder simulator for a differential drive: integer cumulative ticks per wheel with the
// UMBmark systematic errors (unequal wheel radii, wrong wheelbase) and slip.
#include <vector>

#include "core/rng.hpp"
#include "io/dataset.hpp"
#include "sim/trajectory.hpp"

namespace fusionmap {

struct WheelSimOptions {
  double rate_hz = 50.0;               ///< Encoder sample rate, Hz.
  double time_jitter_s = 0.0005;       ///< Std of the sample-time jitter, s.
  double left_radius_scale = 1.002;    ///< True left wheel radius / nominal (unequal diameters).
  double right_radius_scale = 0.998;   ///< True right wheel radius / nominal.
  double wheelbase_scale = 1.03;       ///< True effective wheelbase / nominal.
  double slip_per_radps = 0.02;        ///< Extra wheel rotation per rad/s of yaw rate (slip in turns), fraction.
  double slip_per_mps2 = 0.05;         ///< Extra wheel rotation per m/s^2 of acceleration, fraction.
  double slip_noise = 0.002;           ///< Std of random slip per sample, fraction.
  /// Each sample reaches the host (and is stamped) this much after its sampling instant,
  /// uniform in [min, max] per sample and not reported: the robot's controller over serial, s.
  double stamp_delay_min_s = 0.001;
  double stamp_delay_max_s = 0.006;
  /// Width of the encoder counters, bits: wheels.csv then holds the raw counters, which wrap
  /// (calibration.yaml's wheels.counter_bits tells the reader). They start at a random value.
  int counter_bits = 16;

  void validate(const std::string& where) const;
};

std::vector<WheelTicks> simulate_wheels(const WheelSimOptions& opt, const Calibration& calib, const GroundTruth& gt,
                                        Rng& rng);

}  // namespace fusionmap
