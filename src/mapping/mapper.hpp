#pragma once
// The RGB-D mapper's front end: frames become nodes at the detection rate (mapping/
// node_selector.hpp) at the odometry's pose for their stamp; each node keeps its decimated
// cloud and local occupancy grid in base_link, so the map can be re-assembled at other poses.
// Not here yet (issue 14): the map database, loop closure and proximity detection, graph
// optimisation, and the memory management (STM / WM / LTM).
#include <functional>
#include <string>
#include <vector>

#include "io/calibration.hpp"
#include "io/rgbd.hpp"
#include "mapping/mapper_options.hpp"
#include "mapping/node_selector.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/odometry_source.hpp"
#include "mapping/point_cloud.hpp"

namespace fusionmap::mapping {

struct MapNode {
  int id = 0;
  double t = 0.0;                                            ///< Stamp of its frame, s.
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();  ///< Odometry pose at t.
  Cloud cloud_in_base;                                       ///< Decimated, depth-limited, in base_link.
  LocalGrid grid;
};

struct MapRun {
  std::vector<MapNode> nodes;
  double detection_rate_hz = 0.0;  ///< The rate used (auto: the odometry's measured rate).
  bool rate_is_auto = false;
  int frames = 0;                  ///< Frames in the sequence.
  int too_soon = 0;                ///< Dropped by the detection rate.
  int not_moved = 0;               ///< Dropped by the linear / angular update thresholds.
  int no_pose = 0;                 ///< No odometry pose within max_pose_gap_s of the frame.
  double first_no_pose_t = 0.0;    ///< Stamp of the first such frame, for the report.
  int bad_frames = 0;              ///< Unreadable frames (counted with reasons, skipped).
  std::vector<std::string> bad_frame_reasons;
  std::vector<double> update_ms;   ///< Per node: load, cloud and local grid, ms.
  long raw_points() const;         ///< Points of all node clouds before the voxel filter.
};

/// Runs the front end over a sequence. `progress(done, total)` is called now and then.
MapRun run_mapper(const RgbdSequence& seq, const Calibration& calib, const OdometrySource& odom,
                  const MapperOptions& opt, const std::function<void(int, int)>& progress = {});

/// The nodes' clouds at the given poses (one per node), voxel-filtered as configured.
Cloud assemble_cloud(const std::vector<MapNode>& nodes, const std::vector<Eigen::Isometry3d>& poses,
                     const CloudOptions& opt);

/// The nodes' odometry poses.
std::vector<Eigen::Isometry3d> node_poses(const std::vector<MapNode>& nodes);

}  // namespace fusionmap::mapping
