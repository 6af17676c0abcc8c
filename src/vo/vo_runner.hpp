#pragma once
// Runs the visual odometry over an RGB-D sequence: frames at most `max_rate_hz`, unreadable frames
// skipped and counted with their reason, the gyro's rotation prior when the dataset has an IMU,
// and the results written as a TUM trajectory plus a per-frame CSV (status, counts, covariance).
#include <functional>
#include <string>
#include <vector>

#include "io/dataset.hpp"
#include "io/rgbd.hpp"
#include "vo/gyro_prior.hpp"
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

/// What run_vo does, one frame at a time. A copy taken after any frame resumes from there: the
/// mapping-time experiment re-runs only the frames after the point where a run was changed.
class VoStream {
 public:
  VoStream(const CameraIntrinsics& K, const Calibration& calib, const VoOptions& opt);
  /// Tracks frame e (or skips it for the rate, or counts it bad). `gyro`: the rotation prior
  /// (nullptr or empty: none).
  void process(const RgbdEntry& e, double depth_scale, const GyroPrior* gyro);
  const VoRun& run() const { return run_; }
  VoRun& run() { return run_; }

 private:
  CameraIntrinsics K_;
  RgbdOdometry odo_;
  double min_gap_ = 0.0;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  VoRun run_;
};

/// The gyro prior of a dataset's IMU for the camera (calibration's extrinsics).
GyroPrior camera_gyro_prior(const Calibration& calib, const std::vector<ImuSample>& imu, const VoOptions& opt);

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
