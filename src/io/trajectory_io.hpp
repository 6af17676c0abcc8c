#pragma once
// Trajectory files.
//  - TUM: "t tx ty tz qx qy qz qw" per line, spaces (or commas) between fields, '#' comments.
//  - EuRoC ground truth CSV: "timestamp_ns, px, py, pz, qw, qx, qy, qz[, more columns]".
// Policy for bad content (documented in docs/dataset_format.md):
//  - wrong field count, a non-number, NaN/Inf: ParseError naming file, line and field;
//  - a quaternion whose norm is off by more than 1e-3: ParseError; deviations above 1e-8 are normalised;
//  - timestamps equal to or before the previous line: ParseError (files must be strictly sorted).
#include <string>

#include "io/trajectory.hpp"

namespace fusionmap {

Trajectory read_tum(const std::string& path);
void write_tum(const std::string& path, const Trajectory& traj);
/// The TUM text of a trajectory, 9 decimals for time and position, 9 for the quaternion.
std::string format_tum(const Trajectory& traj);

Trajectory read_euroc_groundtruth(const std::string& path);

/// Reads a TUM file, or a EuRoC CSV when the name ends in ".csv".
Trajectory read_trajectory(const std::string& path);

}  // namespace fusionmap
