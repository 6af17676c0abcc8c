#pragma once
// Where the IPS puts the robot, from some point of the measurement stream on: the filter's start,
// and the health monitor's re-localisation (fusion/health.hpp).
//  - Fixes: the component-wise median of the first few valid fixes within a second, so that one
//    multipath outlier cannot be taken for the start.
//  - Ranges: a system that ranges its anchors round-robin gives one range per stamp, never 3 at
//    once. So the ranges of a short window are multilaterated together (Gauss-Newton in x, y with
//    Huber weights against NLOS ranges). The robot may move during the window: the distance the
//    wheels report over it widens the start variance.
#include <Eigen/Dense>
#include <string>
#include <vector>

#include "fusion/measurement.hpp"

namespace fusionmap::fusion {

/// How a window of single ranges is multilaterated.
struct RangeWindowOptions {
  double window_s = 2.0;     ///< Ranges within this long after the first one are solved together, s.
  double max_window_s = 6.0; ///< Widened up to this until the window holds 3 distinct anchors, s.
  int min_ranges = 6;        ///< Fewer ranges than this (over at least 3 anchors): no location.
  double range_noise_m = 0.05;  ///< Std of one range, m (sets the Huber threshold and the variance floor).
};

struct IpsLocation {
  bool found = false;
  Eigen::Vector2d p_hedge = Eigen::Vector2d::Zero();  ///< The mobile beacon (or tag) in the map, m.
  Eigen::Vector3d lever = Eigen::Vector3d::Zero();    ///< Its lever arm in base_link, m.
  double t = 0.0;            ///< Time the location refers to: the last measurement used, s.
  double variance_m2 = 0.0;  ///< Variance of each coordinate, m^2.
  std::string how;           ///< One line for the log: what it was computed from.
  /// The data closed the window (enough fixes, or one past its span): more measurements after
  /// these would not change the location. False when the measurements ended inside it.
  bool complete = false;
};

/// The median of the first valid fixes (sensor `ips`, kind kIpsPosition) from ms[from] on.
IpsLocation locate_from_fixes(const std::vector<Measurement>& ms, std::size_t from, double noise_m, int ips);

/// Multilaterates the ranges (sensor `ips`, kind kRange) of the first window from ms[from] on;
/// `wheels`: the sensor whose kWheelTwist measurements tell how far the robot moved meanwhile.
IpsLocation locate_from_ranges(const std::vector<Measurement>& ms, std::size_t from, const RangeWindowOptions& opt,
                               int ips, int wheels);

/// Position of a tag at height `h` (m, in the map) from ranges to anchors (3D, in the map), by
/// Gauss-Newton in x, y from `guess`, with Huber weights of threshold `huber_m`. Returns false when
/// it does not converge; `rms_m` gets the weighted RMS residual.
bool multilaterate_planar(const std::vector<Eigen::Vector3d>& anchors, const std::vector<double>& ranges, double h,
                          double huber_m, Eigen::Vector2d& p, double& rms_m);

}  // namespace fusionmap::fusion
