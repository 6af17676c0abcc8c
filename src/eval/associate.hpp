#pragma once
// Timestamp association of two trajectories, as evo's `associate_trajectories`: for each pose of
// the shorter trajectory (the estimate when both are as long), the nearest-in-time pose of the
// other, kept when |dt| <= max_diff; on a tie (equal stamps, or two stamps as near) the first row.
// Optionally the TUM benchmark's greedy one-to-one matching.
#include <vector>

#include "io/trajectory.hpp"

namespace fusionmap {

struct AssociationOptions {
  double max_diff_s = 0.01;  ///< Largest accepted time difference, s (evo's --t_max_diff default).
  double offset_s = 0.0;     ///< Added to the estimate's stamps before matching, s (evo's --t_offset).
  /// TUM RGB-D benchmark's associate.py instead: one-to-one, closest pairs first, |dt| < max_diff
  /// (its default max_diff is 0.02 s).
  bool greedy = false;
};

struct Association {
  std::vector<std::size_t> gt_index;   ///< Matched indices into the ground truth.
  std::vector<std::size_t> est_index;  ///< Matched indices into the estimate, same length.
  std::size_t size() const { return gt_index.size(); }
};

Association associate(const Trajectory& gt, const Trajectory& est, const AssociationOptions& opt = {});

}  // namespace fusionmap
