#pragma once
// The beacon positions refined from a recording, by bundle adjustment over trajectory segments.
// Against a trajectory held fixed, the beacons cannot be refined: the trajectory was fused with the
// surveyed beacons and agrees with them (tried: worse, docs/fusion.md). Over a few seconds,
// though, the smoothed trajectory's shape comes from the wheels and the IMU, and the survey's
// errors only move it as a whole. So the run is cut into segments of `segment_s`, each a rigid
// piece whose pose in the map (x, y, yaw about its centroid) is free, and the beacons and the
// segment poses are solved together from every range (Gauss-Newton, Huber weights, multipath left
// out). The survey is the beacons' prior, and the gauge: without it the beacons and the segments
// could move together.
#include <vector>

#include "fusion/runner.hpp"
#include "io/calibration.hpp"

namespace fusionmap::fusion {

/// A range to one of calibration.yaml's beacons, as the filter saw it (the range scale applied),
/// and where the smoothed trajectory puts the mobile beacon at its time.
struct SmoothedRange {
  double t = 0.0;
  int beacon = 0;            ///< Index into d.calibration.beacons.
  double r = 0.0;            ///< m.
  Eigen::Vector3d p_hedge = Eigen::Vector3d::Zero();  ///< m, in the map.
};

/// The ranges of `ms` (make_measurements of `d`) to calibration.yaml's beacons, matched to `run`,
/// a fusion with an output at every measurement in time order and the smoothed trajectory. Rows
/// with their own anchors, and ranges before the start, are left out.
std::vector<SmoothedRange> smoothed_ranges(const Dataset& d, const std::vector<Measurement>& ms, const FusionRun& run);

struct BeaconRefinementOptions {
  double segment_s = 6.0;          ///< Length of each rigid trajectory segment, s.
  double survey_std_m = 0.01;      ///< Prior std of each surveyed beacon coordinate, m.
  double segment_prior_m = 0.05;   ///< Prior std of each segment's shift, m.
  double segment_prior_rad = 0.05; ///< Prior std of each segment's rotation, rad.
  int iterations = 8;              ///< Gauss-Newton iterations.
  double huber_sigmas = 3.0;       ///< Huber threshold, in range-noise sigmas.
  double cut_sigmas = 5.0;         ///< Ranges further off than this (multipath) are left out.
};

struct BeaconRefinement {
  std::vector<Beacon> beacons;  ///< Refined, in calibration.yaml's order.
  int segments = 0;
  long ranges = 0;              ///< Ranges in the solve.
  double rms_before_m = 0.0, rms_after_m = 0.0;  ///< RMS range residual (inside the cut), m.
};

/// Refines d.calibration.beacons from `run`, a fusion of `d` in ranges mode with an output at
/// every measurement in time order and the smoothed trajectory (`ms`: its measurements, from
/// make_measurements). Ranges are taken as the filter saw them (the range scale applied). The solve
/// starts from d.calibration.beacons (an earlier round's, or the survey), and `survey` (the same
/// beacons as surveyed) is the prior and the gauge.
BeaconRefinement refine_beacons(const Dataset& d, const std::vector<Measurement>& ms, const FusionRun& run,
                                double range_noise_m, const std::vector<Beacon>& survey,
                                const BeaconRefinementOptions& opt = {});

}  // namespace fusionmap::fusion
