#pragma once
// Which frames become map nodes: at most `rate` per second of data (RTAB-Map's detection rate),
// and only after the robot has moved the linear or angular update distance since the last node
// (RGBD/LinearUpdate, RGBD/AngularUpdate). A threshold of 0 is not checked; both 0: every frame
// at the rate.
#include <Eigen/Geometry>

#include "mapping/mapper_options.hpp"

namespace fusionmap::mapping {

enum class FrameDecision { kNode, kTooSoon, kNotMoved };

class NodeSelector {
 public:
  NodeSelector(double rate_hz, const NodeOptions& opt) : period_s_(rate_hz > 0 ? 1.0 / rate_hz : 0.0), opt_(opt) {}

  /// Decides on the frame at t with base_link pose T_map_base. Changes nothing: the caller says
  /// what it did with looked_at() (the frame was considered) and made_node().
  FrameDecision decide(double t, const Eigen::Isometry3d& T_map_base) const;
  void looked_at(double t);
  void made_node(double t, const Eigen::Isometry3d& T_map_base);

 private:
  double period_s_;
  NodeOptions opt_;
  bool have_node_ = false, have_candidate_ = false;
  double t_candidate_ = 0.0;
  Eigen::Isometry3d T_last_node_ = Eigen::Isometry3d::Identity();
};

}  // namespace fusionmap::mapping
