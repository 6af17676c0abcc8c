#pragma once
// RGB-D input: sequences in the TUM RGB-D benchmark's layout (rgb.txt, depth.txt, 16-bit depth PNG
// with scale 5000 per metre) and Open3D's test-data layout (rgbd.match, depth in mm, camera poses
// in Open3D's .log format). Frames load with checks: a missing or corrupt image, a depth/colour
// size mismatch or an all-zero depth is reported with its reason, for the caller to count and skip.
#include <Eigen/Geometry>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "io/calibration.hpp"

namespace fusionmap {

struct RgbdEntry;

/// Makes a frame's files the first time it is loaded: a simulated camera rendered on demand
/// (sim/camera_writer.hpp), so that only the frames a method reads are rendered.
class FrameProvider {
 public:
  virtual ~FrameProvider() = default;
  /// Writes the entry's colour and depth files unless they exist. Throws Error when it cannot.
  virtual void ensure(const RgbdEntry& e) const = 0;
  /// Hands the entry's images over without files, when the provider does that: colour CV_8UC3
  /// (BGR) and depth CV_16UC1 in the sequence's units, as the files would hold them. False: the
  /// files are to be read (after ensure()).
  virtual bool provide(const RgbdEntry& e, cv::Mat& bgr, cv::Mat& depth_raw) const {
    (void)e, (void)bgr, (void)depth_raw;
    return false;
  }
};

struct RgbdEntry {
  double t = 0.0;          ///< Colour stamp, s (the frame index for sequences without stamps).
  double t_depth = 0.0;    ///< Depth stamp, s.
  std::string rgb_path;    ///< Absolute or relative to the working directory.
  std::string depth_path;
  std::shared_ptr<const FrameProvider> provider;  ///< When set, load_frame asks it for the files first.
  int index = -1;          ///< The frame's index in its provider's stream.
};

struct RgbdSequence {
  std::vector<RgbdEntry> frames;
  double depth_scale = 1000.0;  ///< Depth image units per metre.
  CameraIntrinsics intrinsics;
};

struct RgbdFrame {
  double t = 0.0;
  cv::Mat rgb;    ///< CV_8UC3, BGR as OpenCV loads it.
  cv::Mat depth;  ///< CV_32FC1 in metres; 0 = no depth.
};

/// Outcome of loading one frame: ok, or the reason it was skipped.
struct FrameLoad {
  bool ok = false;
  std::string reason;
};

/// TUM RGB-D layout: rgb.txt and depth.txt ("t path" lines, '#' comments), associated one-to-one
/// within max_diff (the benchmark's default 0.02 s). Depth scale 5000; intrinsics from
/// `calibration.yaml` when the directory has one, else the benchmark's defaults (fx 525).
RgbdSequence read_tum_rgbd(const std::string& dir, double max_diff_s = 0.02);

/// Open3D's layout: rgbd.match ("depth colour" per line), camera_primesense.json, depth in mm.
/// Stamps are the frame indices.
RgbdSequence read_open3d_rgbd(const std::string& dir);

/// Open3D .log trajectory: per frame a line "id id next_id" and a 4x4 row-major camera-to-world matrix.
std::vector<Eigen::Isometry3d> read_open3d_log(const std::string& path);

/// Loads the entry's images (made by its provider first, when it has one).
FrameLoad load_frame(const RgbdEntry& e, double depth_scale, RgbdFrame& out);

}  // namespace fusionmap
