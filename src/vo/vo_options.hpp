#pragma once
// Options of the RGB-D visual odometry (config/visual_odometry.yaml explains every key).
#include <string>

namespace fusionmap {

struct VoOptions {
  // Features (OpenCV ORB).
  int max_features = 1000;          ///< ORB keypoints per frame.
  int pyramid_levels = 4;           ///< ORB pyramid levels (scale factor 1.2 between them).
  int fast_threshold = 12;          ///< FAST corner threshold; lower finds more corners on soft textures.
  // Matching.
  double ratio_test = 0.8;          ///< Lowe's ratio: best Hamming distance below this times the second best.
  int max_hamming = 64;             ///< Matches with a larger descriptor distance are dropped (of 256 bits).
  double search_radius_px = 60.0;   ///< Guided search: a keyframe point is matched only this close to its predicted pixel.
  bool use_gyro_prior = true;       ///< Predict each frame's rotation from the IMU gyro (the base method's IMU).
  double max_gyro_disagreement_deg = 2.0;  ///< A pose whose rotation differs from the gyro's by more is rejected (a loss).
  double gyro_bias_rest_s = 0.5;    ///< Gyro bias = mean rate over this first stretch, assumed at rest (0: no bias removal).
  // Pose.
  double min_depth_m = 0.2;         ///< Keyframe points nearer than this are not used.
  double max_depth_m = 6.0;         ///< Nor farther: the stereo error grows with depth squared.
  double ransac_reprojection_px = 2.0;  ///< PnP RANSAC inlier threshold, px.
  int ransac_iterations = 200;      ///< PnP RANSAC iterations.
  double ransac_confidence = 0.999; ///< PnP RANSAC confidence.
  int min_inliers = 20;             ///< Fewer inliers than this is a tracking loss.
  double keyframe_inlier_ratio = 0.4;  ///< A new keyframe when inliers fall below this share of the keyframe's points.
  /// On a lost frame with enough features: restart from it at the predicted pose (true), or stay
  /// lost, keeping the keyframe, until a frame registers with it again (false, as RTAB-Map's
  /// default Odom/ResetCountdown 0).
  bool reset_when_lost = true;
  // Rate.
  double max_rate_hz = 0.0;         ///< Process at most this many frames per second of data (0: every frame).

  /// Throws ConfigError naming `where` and the key when a value is impossible.
  void validate(const std::string& where) const;
};

/// Reads a VO config file (keys as above, under `visual_odometry:`); unknown keys are errors.
VoOptions load_vo_options(const std::string& path);

}  // namespace fusionmap
