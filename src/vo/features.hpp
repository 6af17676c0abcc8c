#pragma once
// ORB features of an RGB-D frame, lifted to 3D with the frame's depth, and guided matching
// between a keyframe's 3D points and a new frame's keypoints (OpenCV features2d).
#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

#include "io/calibration.hpp"
#include "vo/vo_options.hpp"

namespace fusionmap {

struct FrameFeatures {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;                   ///< One ORB row per keypoint.
  std::vector<Eigen::Vector3d> p_in_camera;  ///< 3D point per keypoint (NaN where there is no depth).
  int with_depth = 0;                    ///< Keypoints with a usable depth.
};

/// 2D-3D correspondences: keyframe point i seen at pixel of current keypoint j.
struct Correspondences {
  std::vector<cv::Point3f> p_in_keyframe;
  std::vector<cv::Point2f> px_in_current;
  std::vector<int> current_index;  ///< The current keypoint of each correspondence.
};

class FeatureExtractor {
 public:
  FeatureExtractor(const CameraIntrinsics& K, const VoOptions& opt);
  /// grey: CV_8UC1; depth_m: CV_32FC1, 0 = none.
  FrameFeatures extract(const cv::Mat& grey, const cv::Mat& depth_m) const;

 private:
  CameraIntrinsics K_;
  VoOptions opt_;
  cv::Ptr<cv::ORB> orb_;
};

/// Matches keyframe points that have depth to current keypoints: Hamming distance with Lowe's
/// ratio test, one-to-one. With a predicted pose of the current camera in the keyframe
/// (`T_kf_cur_pred`), only candidates within `search_radius_px` of the keyframe point's predicted
/// pixel are considered (guided search).
Correspondences match_features(const FrameFeatures& keyframe, const FrameFeatures& current,
                               const CameraIntrinsics& K, const VoOptions& opt,
                               const Eigen::Isometry3d* T_kf_cur_pred);

}  // namespace fusionmap
