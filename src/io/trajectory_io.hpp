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

/// KITTI odometry poses: 12 numbers per line (the 3x4 [R|t] row-major), times from a separate file
/// with one stamp per line (as the KITTI odometry benchmark's times.txt).
Trajectory read_kitti(const std::string& poses_path, const std::string& times_path);

/// Reads a TUM file, or a EuRoC CSV when the name ends in ".csv".
Trajectory read_trajectory(const std::string& path);

}  // namespace fusionmap
