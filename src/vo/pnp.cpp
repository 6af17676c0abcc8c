#include "vo/pnp.hpp"

#include <opencv2/calib3d.hpp>

namespace fusionmap {

Eigen::Isometry3d pose_from_params(const Vector6d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d w = p.head<3>();
  const double angle = w.norm();
  if (angle > 1e-15) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  T.translation() = p.tail<3>();
  return T;
}

Vector6d params_from_pose(const Eigen::Isometry3d& T) {
  const Eigen::AngleAxisd aa(T.linear());
  Vector6d p;
  p.head<3>() = aa.angle() * aa.axis();
  p.tail<3>() = T.translation();
  return p;
}

namespace {

cv::Mat camera_matrix(const CameraIntrinsics& K) {
  return (cv::Mat_<double>(3, 3) << K.fx, 0, K.cx, 0, K.fy, K.cy, 0, 0, 1);
}

/// sigma^2 (J^T J)^-1 of the reprojection residuals at the refined pose, and their RMS.
void covariance_at(const std::vector<cv::Point3f>& obj, const std::vector<cv::Point2f>& img, const cv::Mat& Kcv,
                   const cv::Mat& rvec, const cv::Mat& tvec, PnpResult& r) {
  std::vector<cv::Point2f> proj;
  cv::Mat J;
  cv::projectPoints(obj, rvec, tvec, Kcv, cv::noArray(), proj, J);
  double ssr = 0.0;
  for (std::size_t i = 0; i < img.size(); ++i) {
    const cv::Point2f d = proj[i] - img[i];
    ssr += d.x * d.x + d.y * d.y;
  }
  const int n = static_cast<int>(img.size());
  r.rmse_px = std::sqrt(ssr / n);
  Eigen::MatrixXd Je(2 * n, 6);
  for (int i = 0; i < 2 * n; ++i) {
    for (int k = 0; k < 6; ++k) Je(i, k) = J.at<double>(i, k);
  }
  const double sigma2 = ssr / std::max(1, 2 * n - 6);
  const Matrix6d info = Je.transpose() * Je;
  r.cov_params = sigma2 * info.ldlt().solve(Matrix6d::Identity());
}

void select(const Correspondences& c, const std::vector<int>& idx, std::vector<cv::Point3f>& obj,
            std::vector<cv::Point2f>& img) {
  obj.clear();
  img.clear();
  for (int i : idx) {
    obj.push_back(c.p_in_keyframe[i]);
    img.push_back(c.px_in_current[i]);
  }
}

/// Indices of the correspondences that reproject within `threshold_px` at (rvec, tvec).
std::vector<int> consensus(const Correspondences& c, const cv::Mat& Kcv, const cv::Mat& rvec, const cv::Mat& tvec,
                           double threshold_px) {
  std::vector<cv::Point2f> proj;
  cv::projectPoints(c.p_in_keyframe, rvec, tvec, Kcv, cv::noArray(), proj);
  std::vector<int> idx;
  const double t2 = threshold_px * threshold_px;
  for (std::size_t i = 0; i < proj.size(); ++i) {
    const cv::Point2f d = proj[i] - c.px_in_current[i];
    if (d.x * d.x + d.y * d.y < t2) idx.push_back(static_cast<int>(i));
  }
  return idx;
}

}  // namespace

PnpResult solve_pnp(const Correspondences& c, const CameraIntrinsics& K, const VoOptions& opt) {
  PnpResult r;
  if (static_cast<int>(c.p_in_keyframe.size()) < std::max(6, opt.min_inliers)) return r;
  const cv::Mat Kcv = camera_matrix(K);
  cv::Mat rvec(3, 1, CV_64F, cv::Scalar(0)), tvec(3, 1, CV_64F, cv::Scalar(0));
  std::vector<int> inliers;
  // Minimal AP3P hypotheses, then OpenCV's EPnP over the consensus set. (The iterative solver with
  // an extrinsic guess sometimes returned poses with reprojection errors of hundreds of pixels.)
  const bool found = cv::solvePnPRansac(c.p_in_keyframe, c.px_in_current, Kcv, cv::noArray(), rvec, tvec, false,
                                        opt.ransac_iterations, static_cast<float>(opt.ransac_reprojection_px),
                                        opt.ransac_confidence, inliers, cv::SOLVEPNP_AP3P);
  if (!found || static_cast<int>(inliers.size()) < opt.min_inliers) {
    r.inliers = static_cast<int>(inliers.size());
    return r;
  }
  // Refine on the consensus, then once more on every correspondence that the refined pose
  // reprojects within the threshold (RANSAC's set comes from a noisy minimal sample).
  std::vector<cv::Point3f> obj;
  std::vector<cv::Point2f> img;
  select(c, inliers, obj, img);
  cv::solvePnPRefineLM(obj, img, Kcv, cv::noArray(), rvec, tvec);
  inliers = consensus(c, Kcv, rvec, tvec, opt.ransac_reprojection_px);
  if (static_cast<int>(inliers.size()) < opt.min_inliers) return r;
  select(c, inliers, obj, img);
  cv::solvePnPRefineLM(obj, img, Kcv, cv::noArray(), rvec, tvec);
  for (int k = 0; k < 3; ++k) {
    r.params[k] = rvec.at<double>(k);
    r.params[3 + k] = tvec.at<double>(k);
  }
  r.inliers = static_cast<int>(inliers.size());
  r.inlier_index = inliers;
  if (!r.params.allFinite()) return r;
  covariance_at(obj, img, Kcv, rvec, tvec, r);
  // A refinement that wandered off the RANSAC consensus (degenerate or ambiguous geometry) fails.
  r.ok = r.rmse_px <= opt.ransac_reprojection_px && r.cov_params.allFinite();
  return r;
}

}  // namespace fusionmap
