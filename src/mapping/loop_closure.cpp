#include "mapping/loop_closure.hpp"

#include <algorithm>
#include <cmath>

#include "core/angles.hpp"
#include "vo/pnp.hpp"

namespace fusionmap::mapping {

Pose2 planar(const Eigen::Isometry3d& T) {
  return {T.translation().x(), T.translation().y(), std::atan2(T.linear()(1, 0), T.linear()(0, 0))};
}

std::vector<int> proximity_candidates(const std::vector<Pose2>& poses, const std::vector<double>& t, int newest,
                                      const GraphLinkOptions& opt) {
  std::vector<std::pair<double, int>> near;
  const Pose2& p = poses[newest];
  for (int j = 0; j < newest; ++j) {
    if (t[newest] - t[j] < opt.stm_seconds) continue;
    const double d = std::hypot(poses[j].x - p.x, poses[j].y - p.y);
    if (d > opt.proximity_radius_m || std::abs(wrap_angle(poses[j].yaw - p.yaw)) > opt.proximity_max_angle_rad) continue;
    near.push_back({d, j});
  }
  std::sort(near.begin(), near.end());
  std::vector<int> out;
  for (std::size_t k = 0; k < near.size() && static_cast<int>(k) < opt.max_candidates; ++k) out.push_back(near[k].second);
  return out;
}

namespace {

/// base_link of the new node in the old one's, from the old camera in the new one.
Pose2 base_motion(const Eigen::Isometry3d& T_new_old_camera, const Eigen::Isometry3d& T_base_camera) {
  return planar(T_base_camera * T_new_old_camera.inverse() * T_base_camera.inverse());
}

/// d base_motion / d p by central differences, where `at(p)` gives the motion at the perturbation p.
template <int N, typename F>
Eigen::Matrix<double, 3, N> planar_jacobian(F at, double h) {
  Eigen::Matrix<double, 3, N> J;
  for (int k = 0; k < N; ++k) {
    Eigen::Matrix<double, N, 1> d = Eigen::Matrix<double, N, 1>::Zero();
    d[k] = h;
    const Pose2 a = at(d), b = at(-d);
    J.col(k) << (a.x - b.x) / (2 * h), (a.y - b.y) / (2 * h), wrap_angle(a.yaw - b.yaw) / (2 * h);
  }
  return J;
}

/// The covariance of the PnP parameters that the old node's depth errors cause, which PnP's
/// reprojection residuals do not show (a point moved along its ray barely moves its projection
/// when the views are close, yet moves the pose). Each inlier's depth error is sigma = k Z^2
/// (the stereo error model), with k fitted to this registration's own 3D errors (the new node's
/// depth against the old one's carried over, both with that error). First order:
/// d params = -(J^T J)^-1 J^T B dZ, J the reprojection Jacobian in the parameters, B in the depths.
Eigen::Matrix<double, 6, 6> depth_covariance(const Correspondences& c, const PnpResult& r, const FrameFeatures& new_node,
                                             const CameraIntrinsics& K, const Eigen::Isometry3d& T_new_old_camera) {
  using Mat6 = Eigen::Matrix<double, 6, 6>;
  std::vector<double> ratio;
  for (int k : r.inlier_index) {
    const Eigen::Vector3d& p_new = new_node.p_in_camera[c.current_index[k]];
    if (!p_new.allFinite()) continue;
    const cv::Point3f& q = c.p_in_keyframe[k];
    const Eigen::Vector3d d = T_new_old_camera * Eigen::Vector3d(q.x, q.y, q.z) - p_new;
    const double z_old = q.z, z_new = p_new.z();
    ratio.push_back(d.norm() / std::sqrt(std::pow(z_old, 4) + std::pow(z_new, 4)));
  }
  if (ratio.size() < 6) return Mat6::Zero();
  auto mid = ratio.begin() + static_cast<std::ptrdiff_t>(ratio.size() / 2);
  std::nth_element(ratio.begin(), mid, ratio.end());
  const double k_depth = 1.4826 * *mid / std::sqrt(3.0);  // |d| spreads over 3 axes.
  // Per inlier: its 2x6 block of J, and its column of B (2x1, nonzero on its own rows only).
  const Eigen::Matrix<double, 6, 1> base = params_from_pose(T_new_old_camera);
  const Eigen::Matrix3d R = T_new_old_camera.linear();
  Mat6 JtJ = Mat6::Zero();
  std::vector<Eigen::Matrix<double, 6, 1>> JtB;
  std::vector<double> var;
  for (int k : r.inlier_index) {
    const cv::Point3f& q = c.p_in_keyframe[k];
    const Eigen::Vector3d p_old(q.x, q.y, q.z);
    const Eigen::Vector3d p = T_new_old_camera * p_old;
    Eigen::Matrix<double, 2, 3> dproj;
    dproj << K.fx / p.z(), 0, -K.fx * p.x() / (p.z() * p.z()), 0, K.fy / p.z(), -K.fy * p.y() / (p.z() * p.z());
    Eigen::Matrix<double, 2, 6> J;
    for (int a = 0; a < 3; ++a) {  // The rotation vector by central differences; translation exactly.
      Eigen::Matrix<double, 6, 1> dp = Eigen::Matrix<double, 6, 1>::Zero();
      dp[a] = 1e-6;
      J.col(a) = dproj * (pose_from_params(base + dp) * p_old - pose_from_params(base - dp) * p_old) / 2e-6;
    }
    J.rightCols<3>() = dproj;
    JtJ += J.transpose() * J;
    JtB.push_back(J.transpose() * (dproj * R * (p_old / p_old.z())));
    const double sz = k_depth * p_old.z() * p_old.z();
    var.push_back(sz * sz);
  }
  const Eigen::LDLT<Mat6> solver(JtJ);
  Mat6 cov = Mat6::Zero();
  for (std::size_t i = 0; i < JtB.size(); ++i) {
    const Eigen::Matrix<double, 6, 1> a = solver.solve(JtB[i]);
    cov += var[i] * a * a.transpose();
  }
  return cov;
}

Eigen::Matrix3d fixed_covariance(const GraphLinkOptions& g) {
  const double vt = g.loop_sigma_m * g.loop_sigma_m, vr = g.loop_sigma_rad * g.loop_sigma_rad;
  return Eigen::Vector3d(vt, vt, vr).asDiagonal();
}

}  // namespace

void registration_covariance(const Eigen::Isometry3d& T_new_old_camera, const Eigen::Matrix<double, 6, 6>& cov_params,
                             const Eigen::Isometry3d& T_base_camera, const GraphLinkOptions& g, Eigen::Matrix3d& pnp,
                             Eigen::Matrix3d& calibration) {
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  using Vec7 = Eigen::Matrix<double, 7, 1>;
  const Vec6 params = params_from_pose(T_new_old_camera);
  const auto J_pnp = planar_jacobian<6>([&](const Vec6& d) { return base_motion(pose_from_params(params + d), T_base_camera); }, 1e-6);
  pnp = J_pnp * cov_params * J_pnp.transpose();
  // The calibration's error: the mounting perturbed in the camera's frame (rotation vector,
  // translation) and the camera's translation scaled by 1 + s.
  const auto at = [&](const Vec7& d) {
    Eigen::Isometry3d T_cam = T_new_old_camera;
    T_cam.translation() *= 1.0 + d[6];
    return base_motion(T_cam, T_base_camera * pose_from_params(d.head<6>()));
  };
  const auto J_cal = planar_jacobian<7>(at, 1e-6);
  const double vr = g.calibration_rotation_std_rad * g.calibration_rotation_std_rad;
  const double vt = g.calibration_translation_std_m * g.calibration_translation_std_m;
  const double vs = g.calibration_scale_std * g.calibration_scale_std;
  const Vec7 var = (Vec7() << vr, vr, vr, vt, vt, vt, vs).finished();
  calibration = J_cal * var.asDiagonal() * J_cal.transpose();
}

Verification verify_link(const FrameFeatures& old_node, const FrameFeatures& new_node, const CameraIntrinsics& K,
                         const Eigen::Isometry3d& T_base_camera, const VoOptions& vo, const GraphLinkOptions& g) {
  Verification v;
  const Correspondences c = match_features(old_node, new_node, K, vo, nullptr);
  v.matches = static_cast<int>(c.p_in_keyframe.size());
  if (v.matches < g.min_inliers) return v;
  const PnpResult r = solve_pnp(c, K, vo);
  v.inliers = r.inliers;
  if (!r.ok || r.inliers < g.min_inliers) return v;
  // PnP gives the old camera in the new one.
  const Eigen::Isometry3d T_new_old_camera = pose_from_params(r.params);
  v.measured = base_motion(T_new_old_camera, T_base_camera);
  const Eigen::Matrix<double, 6, 6> cov_params = r.cov_params + depth_covariance(c, r, new_node, K, T_new_old_camera);
  registration_covariance(T_new_old_camera, cov_params, T_base_camera, g, v.pnp_covariance, v.calibration_covariance);
  v.covariance = g.loop_weights == "registration" ? Eigen::Matrix3d(v.pnp_covariance + v.calibration_covariance)
                                                              : fixed_covariance(g);
  v.ok = std::isfinite(v.measured.x) && std::isfinite(v.measured.y) && std::isfinite(v.measured.yaw) &&
         v.covariance.allFinite() && v.covariance.determinant() > 0;
  return v;
}

}  // namespace fusionmap::mapping
