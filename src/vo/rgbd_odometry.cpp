#include "vo/rgbd_odometry.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace fusionmap {

const char* vo_status_name(VoStatus s) {
  switch (s) {
    case VoStatus::kInitialised: return "initialised";
    case VoStatus::kTracked: return "tracked";
    case VoStatus::kLost: return "lost";
  }
  return "?";
}

RgbdOdometry::RgbdOdometry(const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera, const VoOptions& opt)
    : K_(K), T_base_camera_(T_base_camera), opt_(opt), extractor_(K, opt) {}

void RgbdOdometry::set_keyframe(FrameFeatures&& f, const Eigen::Isometry3d& T_odom_camera) {
  keyframe_ = std::move(f);
  T_odom_kf_ = T_odom_camera;
  ++keyframe_id_;
}

Matrix6d RgbdOdometry::pose_covariance(const PnpResult& r) const {
  // Central differences of the base_link pose in the PnP parameters, then J Sigma J^T.
  auto pose = [&](const Vector6d& p) { return to_base(T_odom_kf_ * pose_from_params(p).inverse()); };
  Matrix6d J;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    Vector6d dp = Vector6d::Zero();
    dp[k] = h;
    const Eigen::Isometry3d Tp = pose(r.params + dp), Tm = pose(r.params - dp);
    J.block<3, 1>(0, k) = (Tp.translation() - Tm.translation()) / (2 * h);
    const Eigen::AngleAxisd d(Tp.linear() * Tm.linear().transpose());
    J.block<3, 1>(3, k) = d.angle() * d.axis() / (2 * h);
  }
  return J * r.cov_params * J.transpose();
}

VoStep RgbdOdometry::track(const RgbdFrame& frame, const Eigen::Matrix3d* R_prev_cur) {
  VoStep s;
  s.t = frame.t;
  cv::Mat grey;
  cv::cvtColor(frame.rgb, grey, cv::COLOR_BGR2GRAY);
  FrameFeatures cur = extractor_.extract(grey, frame.depth);
  s.features = static_cast<int>(cur.keypoints.size());
  if (!initialised_) {
    if (cur.with_depth < opt_.min_inliers) return s;  // Lost until a frame has enough features.
    initialised_ = true;
    T_odom_prev_ = T_base_camera_;  // odom = base_link at the first frame.
    set_keyframe(std::move(cur), T_odom_prev_);
    t_prev_ = frame.t;
    s.status = VoStatus::kInitialised;
    s.keyframe_id = keyframe_id_;
    s.new_keyframe = true;
    return s;
  }
  // Predicted motion since the previous frame: the gyro's rotation, constant-velocity translation.
  const double dt = frame.t - t_prev_;
  Eigen::Isometry3d T_prev_cur = Eigen::Isometry3d::Identity();
  if (R_prev_cur) T_prev_cur.linear() = *R_prev_cur;
  T_prev_cur.translation() = velocity_in_prev_ * dt;
  const Eigen::Isometry3d T_kf_cur_pred = T_odom_kf_.inverse() * T_odom_prev_ * T_prev_cur;

  const Correspondences c = match_features(keyframe_, cur, K_, opt_, R_prev_cur ? &T_kf_cur_pred : nullptr);
  s.matches = static_cast<int>(c.p_in_keyframe.size());
  const PnpResult r = solve_pnp(c, K_, opt_);
  s.inliers = r.inliers;
  s.keyframe_id = keyframe_id_;
  Eigen::Isometry3d T_odom_cur = T_odom_kf_ * T_kf_cur_pred;
  bool ok = r.ok;
  if (ok) {
    T_odom_cur = T_odom_kf_ * pose_from_params(r.params).inverse();
    // The gyro is the better rotation sensor over a frame gap: a pose that disagrees with it is wrong.
    if (R_prev_cur) {
      const Eigen::Matrix3d R_vo = (T_odom_prev_.inverse() * T_odom_cur).linear();
      ok = Eigen::AngleAxisd(R_prev_cur->transpose() * R_vo).angle() <= opt_.max_gyro_disagreement_deg * M_PI / 180.0;
    }
    ok = ok && T_odom_cur.matrix().allFinite();
  }
  if (!ok) {
    // Lost: coast on the predicted pose (gyro rotation, constant velocity; after a few losses in a
    // row the velocity is no longer trusted). With reset_when_lost a frame with enough features
    // becomes the keyframe there, which breaks the chain of measured poses; a blank one (dark, a
    // bare wall) does not, so the next good frame can still be measured from the old keyframe.
    // Without it the old keyframe stays until a frame registers with it again.
    T_odom_cur = T_odom_kf_ * T_kf_cur_pred;
    if (++consecutive_losses_ > kMaxCoastFrames) velocity_in_prev_.setZero();
    s.status = VoStatus::kLost;
    s.T_odom_base = to_base(T_odom_cur);
    if (opt_.reset_when_lost && cur.with_depth >= opt_.min_inliers) {
      set_keyframe(std::move(cur), T_odom_cur);
      s.new_keyframe = true;
      s.keyframe_id = keyframe_id_;
    }
  } else {
    consecutive_losses_ = 0;
    s.status = VoStatus::kTracked;
    s.rmse_px = r.rmse_px;
    s.T_odom_base = to_base(T_odom_cur);
    s.covariance = pose_covariance(r);
    if (dt > 0) velocity_in_prev_ = (T_odom_prev_.inverse() * T_odom_cur).translation() / dt;
    if (r.inliers < opt_.keyframe_inlier_ratio * keyframe_.with_depth) {
      set_keyframe(std::move(cur), T_odom_cur);
      s.new_keyframe = true;
    }
  }
  T_odom_prev_ = T_odom_cur;
  t_prev_ = frame.t;
  return s;
}

}  // namespace fusionmap
