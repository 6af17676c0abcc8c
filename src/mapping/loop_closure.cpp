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

Verification verify_link(const FrameFeatures& old_node, const FrameFeatures& new_node, const CameraIntrinsics& K,
                         const Eigen::Isometry3d& T_base_camera, const VoOptions& vo, int min_inliers) {
  Verification v;
  const Correspondences c = match_features(old_node, new_node, K, vo, nullptr);
  v.matches = static_cast<int>(c.p_in_keyframe.size());
  if (v.matches < min_inliers) return v;
  const PnpResult r = solve_pnp(c, K, vo);
  v.inliers = r.inliers;
  if (!r.ok || r.inliers < min_inliers) return v;
  // PnP gives the old camera in the new one; base_link of the new node in the old one's.
  const Eigen::Isometry3d T_new_old_camera = pose_from_params(r.params);
  const Eigen::Isometry3d T_old_new_base = T_base_camera * T_new_old_camera.inverse() * T_base_camera.inverse();
  v.measured = planar(T_old_new_base);
  v.ok = T_old_new_base.matrix().allFinite();
  return v;
}

}  // namespace fusionmap::mapping
