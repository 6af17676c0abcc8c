#pragma once
// Trajectory files.
//  - TUM: "t tx ty tz qx qy qz qw" per line, spaces (or commas) between fields, '#' comments.
//  - EuRoC ground truth CSV: "timestamp_ns, px, py, pz, qw, qx, qy, qz[, more columns]".
// Policy for bad content (documented in docs/dataset_format.md):
//  - wrong field count, a non-number, NaN/Inf: ParseError naming file, line and field;
//  - a quaternion whose norm is off by more than 1e-3: ParseError; deviations above 1e-8 are normalised;
//  - timestamps: by default (StampOrder::kStrict, fusion input) a stamp equal to or before the
//    previous line's is a ParseError; evaluation input (kNonDecreasing) accepts equal stamps, and a
//    stamp before the previous line's stays a ParseError.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "io/trajectory.hpp"

namespace fusionmap {

enum class StampOrder {
  kStrict,         ///< Each stamp after the previous one (fusion input).
  kNonDecreasing,  ///< Equal stamps allowed, as published TUM RGB-D and EuRoC files have them (evaluation input).
};

struct StampOptions {
  StampOrder order = StampOrder::kStrict;
  /// With an origin, stamps are read exactly as integer nanoseconds (EuRoC as written; TUM and KITTI
  /// times when they are plain decimals with at most 9 decimals) and stored as
  /// t = (stamp_ns - origin_ns) / 1e9 s, exact to 1 ns within 104 days of the origin. Without one,
  /// t is the stamp in seconds as a double (near 1.4e9 s that resolves about 0.24 us).
  std::optional<int64_t> origin_ns;
};

Trajectory read_tum(const std::string& path, const StampOptions& stamps = {});
void write_tum(const std::string& path, const Trajectory& traj);
/// The TUM text of a trajectory, 9 decimals for time and position, 9 for the quaternion.
std::string format_tum(const Trajectory& traj);

Trajectory read_euroc_groundtruth(const std::string& path, const StampOptions& stamps = {});

/// KITTI odometry poses: 12 numbers per line (the 3x4 [R|t] row-major), times from a separate file
/// with one stamp per line (as the KITTI odometry benchmark's times.txt).
Trajectory read_kitti(const std::string& poses_path, const std::string& times_path, const StampOptions& stamps = {});

/// Reads a TUM file, or a EuRoC CSV when the name ends in ".csv".
Trajectory read_trajectory(const std::string& path, const StampOptions& stamps = {});

/// The first stamp of a trajectory file (TUM, EuRoC .csv, or a KITTI times file), in nanoseconds,
/// exact for EuRoC and for decimal seconds with at most 9 decimals. Throws Error for a file without rows.
int64_t first_stamp_ns(const std::string& path);

/// The number of poses whose stamp equals the previous pose's.
std::size_t count_duplicate_stamps(const Trajectory& traj);

}  // namespace fusionmap
