#pragma once
// Self-calibration of the IPS's range scale from a recording, in ranges mode: every distance reads
// (1 + k dT) times the true one when the air is dT warmer than at installation (the speed of
// sound; 0.34 % at 2 deg C), and no filter that takes the ranges as given can remove that. A pass
// fuses the recording (filter and RTS smoother, an output at every measurement, in time order),
// fixes the smoothed trajectory, and solves for the scale that best explains every range to the
// surveyed beacons (Gauss-Newton with Huber weights against multipath, and a weak prior about 1).
// The next pass fuses with the ranges divided by it. The wheels and the IMU give the trajectory
// its shape and length, which keeps the scale observable.
//
// Then, with `refine_beacons`, the beacon positions: by bundle adjustment over rigid trajectory
// segments (fusion/beacon_refinement.hpp). Solving for them in the same fixed-trajectory
// alternation as the scale made them worse (13.1 -> 15.8 mm mean xy error on paper_v015_w039)
// and the scale wrong (0.9975 for a true 1.0034): a beacon moving outwards explains a longer range
// as well as the scale does, and a trajectory fused with the surveyed beacons agrees with them.
#include <optional>
#include <vector>

#include "fusion/beacon_refinement.hpp"

#include "fusion/config.hpp"
#include "io/dataset.hpp"

namespace fusionmap::fusion {

struct IpsCalibrationOptions {
  void validate() const;  ///< Throws Error naming the first field out of range.
  int passes = 3;                 ///< Fuse-and-solve passes.
  int iterations = 5;             ///< Gauss-Newton iterations in each pass (the trajectory fixed).
  double scale_prior_std = 0.01;  ///< Prior std of the range scale about 1.
  double huber_sigmas = 3.0;      ///< Huber threshold, in range-noise sigmas.
  double cut_sigmas = 5.0;        ///< Ranges further off than this (multipath) are left out, sigmas.
  bool refine_beacons = true;     ///< After the scale, refine the beacon positions.
  /// Rounds of (scale, then beacons), each fused with the last round's scale and beacons (the
  /// survey stays the beacons' prior): the beacons of the first round give a better trajectory
  /// for the second. The first round runs `passes` scale passes, later ones one.
  int rounds = 2;
  BeaconRefinementOptions beacons;
};

struct IpsCalibrationPass {
  int round = 0;              ///< The round it belongs to, from 0.
  double range_scale = 1.0;   ///< Measured distance / true distance after this pass.
  double rms_before_m = 0.0;  ///< RMS range residual against the smoothed trajectory, before the solve, m.
  double rms_after_m = 0.0;   ///< After it, m.
  long ranges = 0;            ///< Ranges in the solve.
};

struct IpsCalibrationResult {
  double range_scale = 1.0;  ///< The final scale (calibration.yaml's ips.range_scale).
  std::vector<IpsCalibrationPass> passes;
  std::vector<Beacon> beacons;  ///< The beacons (refined with refine_beacons; else the survey's).
  std::optional<BeaconRefinement> refinement;  ///< What the beacon refinement did, when it ran.
};

/// The dataset with a calibration applied: its scale and its beacons.
Dataset apply_ips_calibration(Dataset d, const IpsCalibrationResult& c);

/// Calibrates from `d` with `cfg`, which must fuse the IPS in ranges mode; only ranges to the
/// beacons of calibration.yaml count (rows with their own anchors are left as they are). Starts
/// from d.calibration.ips_range_scale. Throws Error when there is nothing to calibrate.
IpsCalibrationResult calibrate_ips(const Dataset& d, const FusionConfig& cfg, const IpsCalibrationOptions& opt = {});

}  // namespace fusionmap::fusion
