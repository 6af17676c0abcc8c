#pragma once
// Options of the RGB-D mapper (`fusionmap map`), one struct per part, with RTAB-Map's names
// beside ours where the idea is the same. config/mapper.yaml explains every key.
#include <string>

namespace fusionmap::mapping {

struct NodeOptions {
  /// Nodes per second at most (RTAB-Map's Rtabmap/DetectionRate); 0 = auto: the odometry's own
  /// measured rate (10 Hz for the fused odometry, 1 Hz for the paper's visual odometry).
  double detection_rate_hz = 0.0;
  double linear_update_m = 0.1;     ///< A frame makes a node only after this much motion (RGBD/LinearUpdate), m.
  double angular_update_rad = 0.1;  ///< ... or this much rotation (RGBD/AngularUpdate), rad.
  double max_pose_gap_s = 0.2;      ///< A frame farther than this from every odometry pose gets none, s.
  /// With the odometry's covariance: no node while its heading std exceeds this, rad (0 = off).
  /// The fused heading is unknown at the start (no magnetometer) and learnt from driving; 0.0349
  /// (2 deg) keeps a driven map from its unsettled start, but a scan turning in place learns its
  /// heading too slowly for that (std 0.2 rad after 7 s) and would make no node, so it is off.
  double max_heading_std_rad = 0.0;
};

struct CloudOptions {
  int decimation = 4;          ///< Every n-th pixel in each image direction (RTAB-Map's export default 4).
  double min_depth_m = 0.2;    ///< Nearer depth is dropped, m.
  double max_depth_m = 4.0;    ///< Farther depth is dropped (RTAB-Map's export default 4 m), m.
  double voxel_size_m = 0.01;  ///< Voxel filter of the assembled cloud, m (0 = none).
};

struct GridOptions {
  double cell_size_m = 0.05;           ///< Occupancy grid resolution (Grid/CellSize), m.
  double max_range_m = 3.0;            ///< Only points nearer the camera than this make the grid (Grid/RangeMax), m.
  double ground_max_height_m = 0.05;   ///< Points below this height above the floor are ground (free), m.
  double obstacle_max_height_m = 1.5;  ///< Points between ground and this height are obstacles, m.
  double hit_log_odds = 0.85;          ///< Log-odds added to a cell an obstacle point falls in.
  double miss_log_odds = -0.4;         ///< Log-odds added to a cell a ray passes through, or with ground.
  double clamp_log_odds = 3.5;         ///< Log-odds are clamped to +-this.
};

struct GraphLinkOptions {
  /// Short-term memory: nodes newer than this (s) are left out of proximity search (RTAB-Map's
  /// STM, 10 nodes there; sized in seconds here so it means the same at 1 Hz and 10 Hz).
  double stm_seconds = 5.0;
  double proximity_radius_m = 1.0;      ///< Nodes this near the new one (odometry) are loop candidates, m.
  double proximity_max_angle_rad = 1.0; ///< ... and facing within this of it, rad.
  int max_candidates = 1;               ///< Nearest candidates verified per node.
  /// Appearance-based loop detection (mapping/vocabulary.hpp): the best visual-word hypothesis
  /// outside short-term memory is verified when its normalised score reaches this; 0 = off.
  double loop_min_score = 0.15;
  int min_inliers = 20;                 ///< PnP RANSAC inliers a link needs (Vis/MinInliers).
  /// How a verified loop or proximity link is weighted: registration (PnP's covariance plus
  /// the camera calibration's error below) or fixed (loop_sigma_m / loop_sigma_rad).
  std::string loop_weights = "fixed";
  double loop_sigma_m = 0.02;           ///< loop_weights fixed: std of a verified link's x and y, m.
  double loop_sigma_rad = 0.02;         ///< loop_weights fixed: std of its yaw, rad.
  /// loop_weights registration: std of the camera mounting's rotation about each axis, rad
  /// (0.5 deg of extrinsic error, and 3 px of principal point, which turns the view the same way).
  double calibration_rotation_std_rad = 0.01;
  double calibration_translation_std_m = 0.005;  ///< ... of the mounting's position on each axis, m.
  /// ... of the scale of the camera's measured translation (focal length, depth scale), relative.
  double calibration_scale_std = 0.005;
  /// Odometry link std when the odometry gives no relative-motion covariance (visual odometry,
  /// a TUM file alone): sigma = floor + fraction x the motion. With fuse's CSV (rel_cov_*
  /// columns) the links take the filter's own relative-motion covariance instead.
  double odometry_sigma_floor_m = 0.002;
  double odometry_sigma_per_m = 0.02;
  double odometry_sigma_floor_rad = 0.005;
  double odometry_sigma_per_rad = 0.1;
  double max_error_sigmas = 3.0;        ///< A loop link worse than this after optimising is rejected (RGBD/OptimizeMaxError).
  /// With the odometry's covariance: each node's odometry pose is an absolute prior, weighted by
  /// the filter's covariance (the fused odometry is in the map frame, anchored by the IPS).
  bool absolute_priors = true;
};

/// RTAB-Map's memory management: short-term memory (graph.stm_seconds), working memory (the
/// nodes searched for loop closures) and long-term memory (the database: nodes moved out of
/// working memory keep only their pose, links and local grid in RAM). Needs a database.
struct MemoryOptions {
  /// An update slower than this moves nodes from working to long-term memory (Rtabmap/TimeThr),
  /// ms; 0 = never for time. Off by default, as RTAB-Map's: with it the machine's load decides
  /// the map (which nodes are searched, which loops are found).
  double time_threshold_ms = 0.0;
  /// Working memory holds at most this many nodes beyond short-term memory (Rtabmap/MemoryThr);
  /// 0 = no limit. RTAB-Map's default is no limit; with the time threshold alone a path that
  /// revisits everything keeps bringing nodes back, and memory and update time keep growing.
  int max_working_memory = 1000;
  int transfer_batch = 20;   ///< Nodes moved per update over the time threshold (oldest of the fewest links first).
  /// Nodes brought back from long-term memory per update at most (Rtabmap/MaxRetrieved): the
  /// nearest proximity candidate when it is in LTM, and the time neighbours of a node a loop
  /// closure links to.
  int max_retrieved = 2;
};

/// The map database (mapping/map_database.hpp), when the mapper writes one.
struct DatabaseOptions {
  /// SQLite's synchronous setting for each node's commit: "full" flushes the WAL to the disk at
  /// every node, so a power loss or OS crash loses at most the node being written (one fsync per
  /// node; docs/mapping.md has its measured cost); "normal" flushes it only at checkpoints, so a
  /// power loss can roll back the nodes since the last checkpoint. A killed process loses at most
  /// the node being written with either.
  std::string synchronous = "full";
};

struct MapperOptions {
  NodeOptions nodes;
  CloudOptions cloud;
  GridOptions grid;
  GraphLinkOptions graph;
  MemoryOptions memory;
  DatabaseOptions database;
  void validate(const std::string& where) const;
};

/// Reads a mapper YAML (top-level `mapper:` map); unknown keys are errors naming them.
MapperOptions load_mapper_options(const std::string& path);
/// The same from YAML text (`name` for messages), e.g. what a map database stores.
MapperOptions mapper_options_from_yaml(const std::string& text, const std::string& name);
/// Every option as config/mapper.yaml spells it; mapper_options_from_yaml reads it back to the
/// same values.
std::string mapper_options_yaml(const MapperOptions& o);

}  // namespace fusionmap::mapping
