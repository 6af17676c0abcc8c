#pragma once
// Relative errors.
//  - RPE as evo computes it: for pose pairs (i, j) a fixed delta apart (frames, metres travelled
//    along the ground truth, or seconds), E = (G_i^-1 G_j)^-1 (P_i^-1 P_j); statistics of |t(E)| and
//    of angle(R(E)) in degrees; consecutive pairs or all pairs.
//  - rpg_trajectory_evaluation's relative error over sub-trajectory lengths: for each start i, the
//    sub-trajectory of length L (distance travelled along the ground truth) is aligned at its first
//    pose and the end-point error is taken; lengths default to 10, 20, 30, 40, 50 % of the length.
#include <string>
#include <vector>

#include "eval/metrics.hpp"
#include "io/trajectory.hpp"

namespace fusionmap {

enum class DeltaUnit { kFrames, kMetres, kSeconds };
DeltaUnit parse_delta_unit(const std::string& s);  ///< "f", "m" or "s".

struct RpeOptions {
  double delta = 1.0;
  DeltaUnit unit = DeltaUnit::kFrames;
  bool all_pairs = false;   ///< evo's --all_pairs: every i, not only i = 0, delta, 2 delta, ...
};

struct RpeResult {
  ErrorStats translation_m;
  ErrorStats rotation_deg;
  std::size_t pairs = 0;
};

/// `gt` and `est` must be matched pose for pose (same length, associated and aligned already).
RpeResult compute_rpe(const Trajectory& gt, const Trajectory& est, const RpeOptions& opt);

struct SegmentError {
  double length_m = 0.0;
  ErrorStats translation_m;          ///< End-point position error of each sub-trajectory.
  ErrorStats translation_percent;    ///< The same as a percentage of length_m.
  ErrorStats yaw_deg;                ///< End-point yaw error.
  std::vector<double> translation_errors_m;  ///< Every sample, for box plots.
};

/// Relative error over sub-trajectory lengths (rpg). Empty `lengths_m` = 10..50 % of the length.
std::vector<SegmentError> compute_segment_errors(const Trajectory& gt, const Trajectory& est,
                                                 std::vector<double> lengths_m = {});

/// Cumulative distance travelled along a trajectory, per pose.
std::vector<double> distances_travelled(const Trajectory& t);

}  // namespace fusionmap
