// Localization against a map (no node made): a frame is registered to the map's nodes as a loop
// closure would be, by the visual words over every node and by proximity to a guess of its pose.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "core/angles.hpp"
#include "mapping/loop_closure.hpp"
#include "mapping/mapper.hpp"

namespace fusionmap::mapping {

Relocalization Mapper::localize(const RgbdFrame& f, const std::optional<Eigen::Isometry3d>& T_map_base_guess) {
  Relocalization r;
  retrievals_left_ = opt_.memory.max_retrieved;
  cv::Mat grey;
  cv::cvtColor(f.rgb, grey, cv::COLOR_BGR2GRAY);
  const FrameFeatures features = extractor_.extract(grey, f.depth);
  const GraphLinkOptions& g = opt_.graph;
  const auto pose_of = [&](int j) { return j < static_cast<int>(run_.graph.poses.size()) ? run_.graph.poses[j] : planar_[j]; };
  // Candidates: the best visual-word hypothesis over the whole map, then the nearest nodes to the guess.
  std::vector<std::pair<int, bool>> candidates;
  if (g.loop_min_score > 0) {
    const LoopHypothesis h = vocabulary_.best_match(vocabulary_.lookup(features.descriptors),
                                                    static_cast<int>(run_.nodes.size()));
    if (h.node >= 0 && h.score >= g.loop_min_score) candidates.push_back({h.node, true});
  }
  if (T_map_base_guess && g.proximity_radius_m > 0) {
    const Pose2 p = planar(*T_map_base_guess);
    std::vector<std::pair<double, int>> near;
    for (int j = 0; j < static_cast<int>(run_.nodes.size()); ++j) {
      const Pose2 q = pose_of(j);
      const double d = std::hypot(q.x - p.x, q.y - p.y);
      if (d <= g.proximity_radius_m && std::abs(wrap_angle(q.yaw - p.yaw)) <= g.proximity_max_angle_rad) near.push_back({d, j});
    }
    std::sort(near.begin(), near.end());
    for (std::size_t k = 0; k < near.size() && static_cast<int>(k) < g.max_candidates; ++k) {
      if (candidates.empty() || candidates.front().first != near[k].second) candidates.push_back({near[k].second, false});
    }
  }
  for (const auto& [j, by_words] : candidates) {
    if (!retrieve(j)) continue;  // In long-term memory, and no retrieval left for this frame.
    ++r.tried;
    const Verification v = verify_link(run_.nodes[j].features, features, K_, calib_.T_base_camera, vo_, g);
    if (!v.ok || v.inliers <= r.inliers) continue;
    r.ok = true;
    r.node = j;
    r.inliers = v.inliers;
    r.by_appearance = by_words;
    r.covariance = v.pnp_covariance + v.calibration_covariance;
    const Pose2 m = compose(pose_of(j), v.measured);
    r.T_map_base = Eigen::Isometry3d::Identity();
    r.T_map_base.linear() = Eigen::AngleAxisd(m.yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r.T_map_base.translation() = Eigen::Vector3d(m.x, m.y, 0.0);
  }
  return r;
}

}  // namespace fusionmap::mapping
