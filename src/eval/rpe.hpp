#pragma once
// Relative errors.
//  - RPE as evo computes it: for pose pairs (i, j) a fixed delta apart (frames, metres travelled, or
//    seconds), E = (G_i^-1 G_j)^-1 (P_i^-1 P_j); statistics of |t(E)| and of angle(R(E)) in degrees;
//    consecutive pairs or all pairs. The pairs are chosen on the estimate (evo's default) or on the
//    ground truth (evo's --pairs_from_reference); see rpe_pairs for the rules.
//  - rpg_trajectory_evaluation's relative error over sub-trajectory lengths: for each start i, the
//    sub-trajectory of length L (distance travelled along the ground truth) is aligned at its first
//    pose and the end-point error is taken; lengths default to 10, 20, 30, 40, 50 % of the length.
#include <string>
#include <utility>
#include <vector>

#include "eval/metrics.hpp"
#include "io/trajectory.hpp"

namespace fusionmap {

enum class DeltaUnit { kFrames, kMetres, kSeconds };
DeltaUnit parse_delta_unit(const std::string& s);  ///< "f", "m" or "s".

struct RpeOptions {
  double delta = 1.0;  ///< Pair spacing; a whole number for frames (as evo).
  DeltaUnit unit = DeltaUnit::kFrames;
  bool all_pairs = false;  ///< evo's --all_pairs: a pair from every pose, not only consecutive pairs.
  /// evo's --pairs_from_reference: choose the pairs on the ground truth; otherwise on the (aligned)
  /// estimate, evo's default. It matters for metres (path lengths differ) and seconds (stamps differ).
  bool pairs_from_reference = false;
  /// evo's rel_delta_tol: all pairs in metres keep (i, j) when |path(i, j) - delta| <= rel_delta_tol * delta.
  double rel_delta_tol = 0.1;
};

using PosePairs = std::vector<std::pair<std::size_t, std::size_t>>;

/// The pairs (i, j), i < j, that RPE compares, chosen on `poses`:
///  - frames (evo's filter_pairs_by_index): consecutive (0, d), (d, 2d), ...; all pairs (i, i + d).
///  - metres, consecutive (evo's filter_pairs_by_path): walk the poses accumulating the path length;
///    where it first reaches delta record the index and restart the sum at 0 there. Pairs are
///    consecutive entries of that list, so pose 0 never starts a pair.
///  - metres, all pairs: for each i, the j > i whose path length from i is nearest to delta (the
///    first on a tie), kept when within rel_delta_tol * delta of it.
///  - seconds (ours; evo has no time unit): j is the first pose at least delta after i; consecutive
///    pairs start at pose 0 and each starts where the previous ended, as frames.
/// Throws Error for a delta that is not > 0, or not whole in frames.
PosePairs rpe_pairs(const Trajectory& poses, const RpeOptions& opt);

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
