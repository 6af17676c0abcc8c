#include "vo/features.hpp"

#include <cmath>
#include <limits>

namespace fusionmap {

FeatureExtractor::FeatureExtractor(const CameraIntrinsics& K, const VoOptions& opt) : K_(K), opt_(opt) {
  orb_ = cv::ORB::create(opt.max_features, 1.2f, opt.pyramid_levels, 19, 0, 2, cv::ORB::HARRIS_SCORE, 31,
                         opt.fast_threshold);
}

FrameFeatures FeatureExtractor::extract(const cv::Mat& grey, const cv::Mat& depth_m) const {
  FrameFeatures f;
  orb_->detectAndCompute(grey, cv::noArray(), f.keypoints, f.descriptors);
  f.p_in_camera.resize(f.keypoints.size(), Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()));
  for (std::size_t i = 0; i < f.keypoints.size(); ++i) {
    const cv::Point2f& px = f.keypoints[i].pt;
    const int u = static_cast<int>(std::lround(px.x)), v = static_cast<int>(std::lround(px.y));
    if (u < 0 || v < 0 || u >= depth_m.cols || v >= depth_m.rows) continue;
    const double z = depth_m.at<float>(v, u);
    if (!(z >= opt_.min_depth_m && z <= opt_.max_depth_m)) continue;
    f.p_in_camera[i] = Eigen::Vector3d((px.x - K_.cx) / K_.fx * z, (px.y - K_.cy) / K_.fy * z, z);
    ++f.with_depth;
  }
  return f;
}

namespace {

/// Allowed (keyframe, current) pairs: current keypoints near each keyframe point's predicted pixel.
cv::Mat guided_mask(const FrameFeatures& kf, const FrameFeatures& cur, const CameraIntrinsics& K, double radius,
                    const Eigen::Isometry3d& T_kf_cur) {
  cv::Mat mask(static_cast<int>(kf.keypoints.size()), static_cast<int>(cur.keypoints.size()), CV_8U, cv::Scalar(0));
  const Eigen::Isometry3d T_cur_kf = T_kf_cur.inverse();
  const double r2 = radius * radius;
  for (std::size_t i = 0; i < kf.keypoints.size(); ++i) {
    if (!kf.p_in_camera[i].allFinite()) continue;
    const Eigen::Vector3d p = T_cur_kf * kf.p_in_camera[i];
    if (p.z() <= 0.05) continue;
    const double u = K.fx * p.x() / p.z() + K.cx, v = K.fy * p.y() / p.z() + K.cy;
    auto* row = mask.ptr<uint8_t>(static_cast<int>(i));
    for (std::size_t j = 0; j < cur.keypoints.size(); ++j) {
      const double du = cur.keypoints[j].pt.x - u, dv = cur.keypoints[j].pt.y - v;
      if (du * du + dv * dv < r2) row[j] = 1;
    }
  }
  return mask;
}

}  // namespace

Correspondences match_features(const FrameFeatures& kf, const FrameFeatures& cur, const CameraIntrinsics& K,
                               const VoOptions& opt, const Eigen::Isometry3d* T_kf_cur_pred) {
  Correspondences c;
  if (kf.descriptors.empty() || cur.descriptors.empty()) return c;
  cv::Mat mask;
  if (T_kf_cur_pred) {
    mask = guided_mask(kf, cur, K, opt.search_radius_px, *T_kf_cur_pred);
  } else {
    mask = cv::Mat(kf.descriptors.rows, cur.descriptors.rows, CV_8U, cv::Scalar(0));
    for (std::size_t i = 0; i < kf.p_in_camera.size(); ++i) {
      if (kf.p_in_camera[i].allFinite()) mask.row(static_cast<int>(i)).setTo(1);
    }
  }
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> knn;
  matcher.knnMatch(kf.descriptors, cur.descriptors, knn, 2, mask);
  // Best keyframe match per current keypoint, so that the correspondences are one-to-one.
  std::vector<int> best_kf(cur.keypoints.size(), -1);
  std::vector<float> best_dist(cur.keypoints.size(), std::numeric_limits<float>::max());
  for (const auto& m : knn) {
    if (m.empty() || m[0].distance > opt.max_hamming) continue;
    if (m.size() > 1 && m[0].distance >= opt.ratio_test * m[1].distance) continue;
    if (m[0].distance < best_dist[m[0].trainIdx]) {
      best_dist[m[0].trainIdx] = m[0].distance;
      best_kf[m[0].trainIdx] = m[0].queryIdx;
    }
  }
  for (std::size_t j = 0; j < best_kf.size(); ++j) {
    if (best_kf[j] < 0) continue;
    const Eigen::Vector3d& p = kf.p_in_camera[best_kf[j]];
    c.p_in_keyframe.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
    c.px_in_current.push_back(cur.keypoints[j].pt);
    c.current_index.push_back(static_cast<int>(j));
  }
  return c;
}

}  // namespace fusionmap
