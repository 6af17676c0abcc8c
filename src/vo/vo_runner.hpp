#pragma once
// Runs the visual odometry over an RGB-D sequence: frames at most `max_rate_hz`, unreadable frames
// skipped and counted with their reason, the gyro's rotation prior when the dataset has an IMU,
// and the results written as a TUM trajectory plus a per-frame CSV (status, counts, covariance).
#include <functional>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "io/rgbd.hpp"
#include "vo/rgbd_odometry.hpp"

namespace fusionmap {

struct VoRun {
  std::vector<VoStep> steps;         ///< One per processed frame.
  int frames = 0;                    ///< Frames in the sequence.
  int skipped_for_rate = 0;          ///< Not processed because of max_rate_hz.
  int bad_frames = 0;                ///< Unreadable frames (missing, corrupt, size mismatch, no depth).
  std::vector<std::string> bad_frame_reasons;  ///< The first reasons, for the report.
  int losses = 0;                    ///< Tracking losses (frames lost after the first pose).
  int lost_before_init = 0;          ///< Frames processed before the first pose (too few features with depth).
  int keyframes = 0;
  bool gyro_prior = false;           ///< Whether the gyro rotation prior was used.
  double track_seconds = 0.0;        ///< Wall time inside the odometry (features, matching, PnP).
  double load_seconds = 0.0;         ///< Wall time decoding images.
};

/// The RGB-D sequence of a directory: the TUM layout (rgb.txt, depth.txt) or Open3D's (rgbd.match).
RgbdSequence read_rgbd_sequence(const std::string& dir);

/// `imu` may be empty (no prior). Calls `progress(done, total)` now and then.
VoRun run_vo(const RgbdSequence& seq, const Calibration& calib, const std::vector<ImuSample>& imu,
             const VoOptions& opt, const std::function<void(int, int)>& progress = {});

/// The tracked and initialised frames' base_link poses (what vo.tum holds).
Trajectory vo_trajectory(const VoRun& run);

/// Writes `tum_path` (tracked frames: base_link in odom) and, beside it, `<stem>.csv` with every
/// processed frame's status, feature / match / inlier counts, reprojection RMS, keyframe and the
/// 21 upper-triangle entries of the 6x6 pose covariance (x y z roll pitch yaw).
void write_vo(const std::string& tum_path, const VoRun& run);

}  // namespace fusionmap
