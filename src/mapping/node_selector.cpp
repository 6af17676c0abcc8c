#include "mapping/node_selector.hpp"

namespace fusionmap::mapping {

FrameDecision NodeSelector::decide(double t, const Eigen::Isometry3d& T_map_base) const {
  // The rate: a frame is looked at only one period after the last one looked at, as RTAB-Map's
  // detection rate drops the frames in between (1e-9 absorbs stamp rounding).
  if (have_candidate_ && t - t_candidate_ < period_s_ - 1e-9) return FrameDecision::kTooSoon;
  if (have_node_) {
    // A threshold of 0 is no condition; with both 0 every frame at the rate is a node.
    const Eigen::Isometry3d d = T_last_node_.inverse() * T_map_base;
    const bool moved = opt_.linear_update_m <= 0 || d.translation().norm() >= opt_.linear_update_m;
    const bool turned = opt_.angular_update_rad <= 0 || Eigen::AngleAxisd(d.linear()).angle() >= opt_.angular_update_rad;
    const bool any = opt_.linear_update_m > 0 || opt_.angular_update_rad > 0;
    if (any && !(opt_.linear_update_m > 0 && moved) && !(opt_.angular_update_rad > 0 && turned)) {
      return FrameDecision::kNotMoved;
    }
  }
  return FrameDecision::kNode;
}

void NodeSelector::looked_at(double t) {
  have_candidate_ = true;
  t_candidate_ = t;
}

void NodeSelector::made_node(double t, const Eigen::Isometry3d& T_map_base) {
  looked_at(t);
  have_node_ = true;
  T_last_node_ = T_map_base;
}

}  // namespace fusionmap::mapping
