#pragma once
// Frame-to-keyframe RGB-D visual odometry: ORB features of each frame are matched to the
// keyframe's 3D points (guided by a predicted pose: gyro rotation, constant-velocity translation)
// and the pose comes from PnP RANSAC. A frame with fewer than `min_inliers` inliers is a
// tracking loss: it is counted and gets no measured pose. If it has enough features, tracking
// restarts from it at the predicted pose (gyro rotation and the last velocity, for up to three
// losses in a row), which breaks the chain of measured poses (vo.csv marks it: a lost row that
// is a new keyframe); a blank frame leaves the keyframe as it was. Poses are of base_link in the
// odom frame (base_link at the first frame), through the camera extrinsic T_base_camera.
#include <Eigen/Geometry>

#include "io/rgbd.hpp"
#include "vo/features.hpp"
#include "vo/pnp.hpp"
#include "vo/vo_options.hpp"

namespace fusionmap {

enum class VoStatus { kInitialised, kTracked, kLost };
const char* vo_status_name(VoStatus s);

struct VoStep {
  VoStatus status = VoStatus::kLost;
  double t = 0.0;
  Eigen::Isometry3d T_odom_base = Eigen::Isometry3d::Identity();
  /// Covariance of T_odom_base given its keyframe's pose: position (odom axes) then rotation
  /// (small angles about odom axes), ROS's x y z roll pitch yaw order. Zero when not tracked.
  Matrix6d covariance = Matrix6d::Zero();
  int features = 0;      ///< ORB keypoints in the frame.
  int matches = 0;       ///< Correspondences with the keyframe.
  int inliers = 0;       ///< PnP RANSAC inliers.
  double rmse_px = 0.0;  ///< Reprojection RMS of the inliers.
  int keyframe_id = 0;   ///< Keyframe the pose was measured from.
  bool new_keyframe = false;  ///< This frame became the next keyframe.
};

class RgbdOdometry {
 public:
  RgbdOdometry(const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera, const VoOptions& opt);

  /// Tracks one frame. `R_prev_cur` is the camera's rotation since the previous frame given to
  /// track() (from the gyro), or nullptr for none.
  VoStep track(const RgbdFrame& frame, const Eigen::Matrix3d* R_prev_cur);

 private:
  Eigen::Isometry3d to_base(const Eigen::Isometry3d& T_odom_camera) const {
    return T_odom_camera * T_base_camera_.inverse();
  }
  void set_keyframe(FrameFeatures&& f, const Eigen::Isometry3d& T_odom_camera);
  Matrix6d pose_covariance(const PnpResult& r) const;

  CameraIntrinsics K_;
  Eigen::Isometry3d T_base_camera_;
  VoOptions opt_;
  FeatureExtractor extractor_;
  bool initialised_ = false;
  FrameFeatures keyframe_;
  Eigen::Isometry3d T_odom_kf_ = Eigen::Isometry3d::Identity();    ///< Keyframe camera in odom.
  Eigen::Isometry3d T_odom_prev_ = Eigen::Isometry3d::Identity();  ///< Previous camera in odom.
  Eigen::Vector3d velocity_in_prev_ = Eigen::Vector3d::Zero();     ///< Camera velocity in the previous camera's axes, m/s.
  double t_prev_ = 0.0;
  int keyframe_id_ = 0;
  int consecutive_losses_ = 0;
  static constexpr int kMaxCoastFrames = 3;  ///< Losses in a row that still predict with the last velocity.
};

}  // namespace fusionmap
