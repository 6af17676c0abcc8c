#pragma once
// REP-105 frames from one parameter set, as robot_localization's two-filter setup gives them:
//   - the local estimate fuses every source but the absolute ones (wheels, IMU, twists, poses;
//     not the IPS fixes or the ranges): it is continuous and gives odom -> base_link;
//   - the global estimate fuses every source in map_frame: it gives map -> base_link, and
//     map -> odom = T_map_base * T_odom_base^-1 at each output time.
// So odom -> base_link never steps when a fix corrects the robot; map -> odom takes the step.
#include <string>

#include "fusion/bag_fusion.hpp"
#include "io/trajectory.hpp"

namespace fusionmap::fusion {

/// Whether the config has absolute sources (ips, range).
bool has_absolute_sources(const BagFusionConfig& cfg);
/// Whether one config gives both REP-105 estimates: it has absolute sources and its world frame
/// is not the map (world_frame map is robot_localization's map-frame node: one estimate, in map).
bool splits_rep105(const BagFusionConfig& cfg);

struct Rep105Configs {
  BagFusionConfig local;   ///< cfg without its ips and range sources, in cfg.world_frame (odom).
  BagFusionConfig global;  ///< All of cfg, in cfg.map_frame (range anchors are looked up from it).
};
Rep105Configs split_rep105(const BagFusionConfig& cfg);

/// The largest steps between consecutive poses of a trajectory.
struct StepStats {
  double largest_m = 0.0;    ///< Position, m.
  double at_t = 0.0;         ///< The later pose's time, s.
  double largest_rad = 0.0;  ///< Heading (yaw), rad.
  /// The largest change of step, |p[k] - 2 p[k-1] + p[k-2]|, m: what motion does not explain. A
  /// robot's acceleration gives a dt^2 a (0.4 mm at 50 Hz and 1 m/s^2); a correction that moves
  /// the estimate gives its own size.
  double largest_jump_m = 0.0;
  double jump_at_t = 0.0;
};
StepStats largest_step(const Trajectory& tr);

struct Rep105Run {
  BagFusionRun local;      ///< odom -> base_link at the config's frequency.
  BagFusionRun global;     ///< map -> base_link at the same output times.
  Trajectory map_to_odom;  ///< T_map_odom at every output time both estimates have.
  StepStats odom_steps;    ///< Of local.filtered.
};

/// Both estimates on a bag. Throws Error as fuse_bag does, and when the config has no absolute
/// source (then fuse_bag alone is the answer).
Rep105Run fuse_bag_rep105(const Bag& bag, const BagFusionConfig& cfg);

/// T_map_odom = T_map_base * T_odom_base^-1 at each time both trajectories have (they share the
/// output grid k / frequency).
Trajectory map_to_odom(const Trajectory& map_base, const Trajectory& odom_base);

}  // namespace fusionmap::fusion
