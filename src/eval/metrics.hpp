#pragma once
// Absolute trajectory error. The paper's ATE is the mean Euclidean distance; evo's statistics
// (rmse, mean, median, std, min, max, sse) are all given.
#include <string>
#include <vector>

#include "eval/align.hpp"
#include "eval/associate.hpp"
#include "io/trajectory.hpp"

namespace fusionmap {

/// Summary statistics of a set of errors, as evo prints them (std is the population std).
struct ErrorStats {
  double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
  std::size_t n = 0;
};
ErrorStats compute_stats(std::vector<double> errors);

struct AteOptions {
  AssociationOptions association;
  AlignMode align = AlignMode::kSE3;
  std::size_t n_align = 0;  ///< Align on the first n matched poses only; 0 = all. se3/sim3 need n >= 3.
};

struct AteResult {
  std::size_t matched = 0;          ///< Matched pose pairs.
  Alignment alignment;              ///< Applied to the estimate.
  ErrorStats translation_m;         ///< Position error, m. The paper's ATE is translation_m.mean.
  ErrorStats rotation_deg;          ///< Orientation error angle, degrees.
  std::vector<double> t;            ///< Stamps of the matched ground-truth poses.
  std::vector<double> translation_errors_m;
  std::vector<Eigen::Vector3d> error_vectors_m;  ///< Aligned estimate minus ground truth, per pair.
  Trajectory gt_matched;   ///< The matched ground-truth poses.
  Trajectory est_aligned;  ///< The matched estimate poses with the alignment applied.
};

/// Throws Error when the trajectories do not overlap in time or too few poses match.
AteResult compute_ate(const Trajectory& gt, const Trajectory& est, const AteOptions& opt = {});

}  // namespace fusionmap
