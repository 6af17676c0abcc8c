#pragma once
// The per-frame CSV that `fusionmap vo` writes beside its TUM trajectory (vo.tum -> vo.csv): one
// row per processed frame with its tracking status. The TUM file holds only tracked frames, so
// the CSV is where a reader learns that a tracking loss broke the chain of relative poses.
#include <string>
#include <vector>

namespace fusionmap {

/// The CSV's columns: stamp, status, counts, reprojection RMS, keyframe, and the 21 upper-triangle
/// entries of the 6x6 pose covariance.
const std::vector<std::string>& vo_csv_columns();

/// The CSV beside a TUM trajectory: same stem, extension .csv.
std::string vo_csv_path(const std::string& tum_path);

/// Stamps of the tracked frames that follow a loss that moved the keyframe (a "lost" row with
/// new_keyframe 1): their pose was measured from a keyframe placed at a dead-reckoned pose, so the
/// motion from the previous tracked pose to them is not a VO measurement. Empty when there is no
/// CSV beside `tum_path`. A malformed CSV is a ParseError naming its file and line.
std::vector<double> read_vo_chain_starts(const std::string& tum_path);

}  // namespace fusionmap
