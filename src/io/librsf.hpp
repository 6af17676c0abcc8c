#pragma once
// libRSF text recordings (TU Chemnitz's robust sensor fusion library; e.g. its "Labyrinth"
// UWB dataset), and their import into a fusionmap dataset directory (docs/dataset_format.md).
//
// One measurement per line, fields separated by spaces, the type first:
//   range2    t_s range_m variance_m2 anchor_x_m anchor_y_m anchor_id snr
//   odom2diff t_s v_left_mps v_right_mps v_y_mps half_track_m var_left var_right var_y
//   (as libRSF's OdometryFactor2DDifferential reads them: the wheels are vx -+ b vyaw, b half the
//   track; its readme calls the first column the right wheel and b the distance between the wheels)
//   point2    t_s x_m y_m c_xx c_xy c_yx c_yy        (ground truth; the covariance is unused)
// Blank lines are skipped. Anything else is a ParseError naming the file, the line and why: an
// unknown type, a wrong field count, a non-number, NaN or Inf, a variance <= 0, a negative
// range, a wheelbase <= 0 or different from the first line's, or a stamp before the previous
// one of the same type (odom2diff and point2 also reject an equal stamp, as the dataset's
// wheel_speeds.csv and groundtruth.txt readers do).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "io/dataset.hpp"

namespace fusionmap {

/// A planar range to an anchor (range2).
struct RsfRange {
  double t = 0.0;
  double range_m = 0.0;
  double variance_m2 = 0.0;
  Eigen::Vector2d anchor = Eigen::Vector2d::Zero();  ///< Anchor position, m.
  int anchor_id = 0;
  double snr = 0.0;
};

/// Differential-drive odometry: the two wheels' speeds (odom2diff).
struct RsfOdometry {
  double t = 0.0;
  double v_left_mps = 0.0, v_right_mps = 0.0, v_y_mps = 0.0;
  double half_track_m = 0.0;  ///< Centre to each wheel, m (libRSF's "WheelBase").
  double var_left = 0.0, var_right = 0.0, var_y = 0.0;  ///< Variances, (m/s)^2.
};

/// A ground-truth position (point2).
struct RsfPoint {
  double t = 0.0;
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
};

struct RsfRecording {
  std::vector<RsfRange> ranges;
  std::vector<RsfOdometry> odometry;
  std::vector<RsfPoint> points;
};

/// Reads a libRSF text file. Throws ParseError (file, line, why) on any bad line, Error when the
/// file cannot be read.
RsfRecording read_librsf(const std::string& path);

/// What an import wrote.
struct RsfImport {
  Dataset dataset;                      ///< The ranges, wheel speeds, ground truth and calibration written.
  std::map<int, Eigen::Vector3d> anchors;  ///< Each anchor id at its first range's position (z = 0).
  std::optional<double> wheelbase_m;    ///< Wheel to wheel: twice the odom2diff lines' half track (all equal), when there are any.
  long lateral_speeds_dropped = 0;      ///< odom2diff lines whose v_y was not 0 (the dataset has no v_y).
  std::vector<std::string> files;       ///< The files written, in the output directory.
};

/// The dataset of a libRSF recording, in memory: ips_ranges (per-row anchors at z = 0, valid,
/// no latency, the anchor id as beacon address), wheel_speeds (left from v_left, right from
/// v_right), groundtruth (z = 0, identity orientation: libRSF gives positions only) and the
/// calibration (the wheelbase; the tag at base_link's origin; no beacons). `truth` holds the
/// ground truth when it is in its own file; point2 lines in both is an error, and so is a truth
/// file with other lines. `source` names the input in errors.
RsfImport librsf_to_dataset(const RsfRecording& input, const std::optional<RsfRecording>& truth,
                            const std::string& source, const std::string& truth_source = "");

struct RsfImportOptions {
  std::optional<std::string> truth;  ///< A separate ground-truth file (point2 lines).
  bool force = false;                ///< Write into an output directory that is not empty.
};

/// Reads `input` (and the truth file), then writes ips_ranges.csv, wheel_speeds.csv,
/// groundtruth.txt and calibration.yaml into `out_dir`, each file atomically, only those with
/// content. An existing non-empty `out_dir` is an error unless `force`; nothing is written when
/// the input has an error.
RsfImport import_librsf(const std::string& input, const std::string& out_dir, const RsfImportOptions& opt = {});

/// calibration.yaml for an imported recording: only what the import knows, the rest defaulted.
std::string format_librsf_calibration(const RsfImport& imp);

}  // namespace fusionmap
