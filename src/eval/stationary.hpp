#pragma once
// Analysis of an estimate while the robot stands still (the paper's Fig. 2): per-axis error over
// time, its std and peak-to-peak, the largest jump between consecutive estimates, and the drift
// rate (least-squares slope of the error against time).
#include <vector>

#include "eval/metrics.hpp"

namespace fusionmap {

struct StationaryStats {
  Eigen::Vector3d mean_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d peak_to_peak_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d drift_mps = Eigen::Vector3d::Zero();  ///< Slope of the error per axis, m/s.
  double max_jump_m = 0.0;         ///< Largest |p_{k+1} - p_k| of the estimate.
  double max_jump_t = 0.0;         ///< When it happened, s.
  double duration_s = 0.0;
};

/// From an ATE result (its stamps and error vectors) and the estimate positions in the same order.
StationaryStats analyse_stationary(const std::vector<double>& t, const std::vector<Eigen::Vector3d>& error_m,
                                   const std::vector<Eigen::Vector3d>& est_positions);

}  // namespace fusionmap
