#pragma once
// The map database (SQLite, WAL mode): every node with its odometry and optimised pose, its
// colour (JPEG) and depth (16-bit PNG) images, its visual words and local occupancy grid, its
// update statistics, every link, and the vocabulary's words. It is the long-term memory: nodes
// moved out of working memory are brought back from it. Each node is committed in its own
// transaction, so a crash (kill -9) loses at most the node being written, and the file always
// opens; with Synchronous::kFull (the default) that holds for a power loss too. A fusionmap map
// carries PRAGMA application_id 'FMAP' and its schema version in PRAGMA user_version; any other
// file is refused with a reason. docs/mapping.md has the schema.
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "io/calibration.hpp"
#include "io/rgbd.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/pose_graph.hpp"

struct sqlite3;

namespace fusionmap::mapping {

/// 1: nodes, images, links. 2: also words, local grids, node statistics (a version-1 map is
/// upgraded in place when opened: the tables are added, and its nodes have none of them).
inline constexpr int kMapSchemaVersion = 2;

struct StoredNode {
  int id = 0;  ///< 1-based, in creation order.
  double t = 0.0;
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();  ///< Odometry pose.
  RgbdFrame frame;                                               ///< Decoded images (when asked for).
  bool has_words = false;
  std::vector<int> words;  ///< Its descriptors' word ids in the stored vocabulary.
  bool has_grid = false;
  LocalGrid grid;
};

/// What a node adds besides its images and links.
struct NodeExtras {
  const std::vector<int>* words = nullptr;  ///< Its word ids.
  int first_new_word = 0;                   ///< Words [first_new_word, ...) are new with this node:
  cv::Mat new_word_descriptors;             ///< their descriptors, one row each.
  const LocalGrid* grid = nullptr;
  const Eigen::Matrix3d* covariance = nullptr;           ///< The odometry's (x, y, yaw), when it has one...
  const Eigen::Matrix3d* relative_covariance = nullptr;  ///< ...and of its motion since the previous node.
};

/// A node's odometry covariance as stored (what map-reprocess gives the mapper again).
struct NodeCovariance {
  int node_id = 0;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  std::optional<Eigen::Matrix3d> relative;
};

/// Per-node statistics, written after the node's update.
struct NodeStatistics {
  double update_ms = 0.0;
  int working_memory = 0;   ///< Nodes in working memory (STM included) after the update.
  int long_term_memory = 0; ///< Nodes in long-term memory after it.
};

/// SQLite's PRAGMA synchronous for the node commits (the file is in WAL mode). kNormal: when
/// add_node returns, the node is in the WAL file in the OS's cache, which a killed process cannot
/// lose, but the WAL reaches the disk only at checkpoints, so a power loss can roll back the
/// nodes since the last one. kFull: the WAL is also flushed to the disk (fsync) at every node
/// commit, so a power loss loses at most the node being written.
enum class Synchronous { kNormal, kFull };
const char* synchronous_name(Synchronous s);  ///< "normal" or "full", as config/mapper.yaml spells them.

/// How a map file is kept, for `fusionmap map-info`.
struct Durability {
  std::string journal_mode;  ///< SQLite keeps it in the file: "wal" for a fusionmap map.
  /// SQLite does not keep PRAGMA synchronous, so the map's meta table does: the setting the last
  /// node was committed with ("full" or "normal"), or "" for a map written before it was kept.
  std::string synchronous;
};

/// The camera a map was made with (its intrinsics and its mounting on the robot): stored with the
/// map, so that its nodes are rebuilt and its cloud assembled with the camera that took the images.
struct MapCamera {
  CameraIntrinsics K;
  Eigen::Isometry3d T_base_camera = Eigen::Isometry3d::Identity();
};

struct MapCounts {
  int nodes = 0;
  int links_odometry = 0, links_proximity = 0, links_loop = 0;
  Eigen::Vector2d min_xy = Eigen::Vector2d::Zero(), max_xy = Eigen::Vector2d::Zero();  ///< Extent of the node poses, m.
  double t_first = 0.0, t_last = 0.0;
};

class MapDatabase {
 public:
  /// Opens or creates `path`. An existing file that is not a fusionmap map, has a newer schema,
  /// or is corrupt is an Error naming the file and why. A WAL left by a crash is recovered here:
  /// its complete commits are kept, a torn last one is dropped.
  explicit MapDatabase(const std::string& path, Synchronous node_commits = Synchronous::kFull);
  ~MapDatabase();
  MapDatabase(const MapDatabase&) = delete;
  MapDatabase& operator=(const MapDatabase&) = delete;

  /// Stores a node and the links that end at it, in one transaction. `depth_scale`: units per
  /// metre of the stored 16-bit depth.
  void add_node(int id, double t, const Eigen::Isometry3d& T_map_base, const RgbdFrame& frame, double depth_scale,
                const std::vector<Link>& links_to_it, const NodeExtras& extras = {});
  void add_statistics(int id, const NodeStatistics& s);
  /// One node with its images, words and grid (an Error when there is no such node).
  StoredNode load_node(int id) const;
  /// The vocabulary's word descriptors in id order (CV_8U, 32 bytes a row).
  cv::Mat word_descriptors() const;
  /// The nodes' stored odometry covariances, in node order (only the nodes that had one).
  std::vector<NodeCovariance> odometry_covariances() const;
  std::vector<NodeStatistics> statistics() const;  ///< In node order.
  /// Replaces the optimised poses (one per node, in id order), in one transaction.
  void set_optimized(const std::vector<Pose2>& poses);
  /// Each node's optimised x, y, yaw, in node order (none where the map was not optimised).
  std::vector<std::optional<Pose2>> optimized() const;

  /// Nodes in id order, with their words and grids when stored; with `images`, their frames
  /// decoded (depth in metres).
  std::vector<StoredNode> nodes(bool images) const;
  std::vector<Link> links() const;  ///< Node indices are 0-based (id - 1).
  MapCounts counts() const;
  /// PRAGMA integrity_check's answer ("ok" when sound).
  std::string integrity() const;
  /// The setting of the node commits from now on (the next node records it in the meta table).
  void set_synchronous(Synchronous s);
  /// The connection's PRAGMA synchronous as SQLite reports it ("normal" or "full").
  std::string connection_synchronous() const;
  Durability durability() const;
  /// The map's camera, when stored (maps from before it was kept have none).
  void set_camera(const MapCamera& c);
  std::optional<MapCamera> camera() const;
  /// One key of the meta table (the camera, the mapper's options as YAML, the synchronous setting).
  void set_meta(const std::string& key, const std::string& value);
  std::optional<std::string> meta(const std::string& key) const;
  const std::string& path() const { return path_; }

 private:
  void exec(const std::string& sql) const;
  void check_or_create();
  void apply_synchronous(Synchronous s) const;
  sqlite3* db_ = nullptr;
  std::string path_;
  Synchronous sync_ = Synchronous::kFull;
  bool sync_recorded_ = false;  ///< The meta table has sync_ (written with the first node after a change).
};

}  // namespace fusionmap::mapping
