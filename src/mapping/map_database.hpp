#pragma once
// The map database (SQLite, WAL mode): every node with its odometry and optimised pose, its
// colour (JPEG) and depth (16-bit PNG) images, and every link. Each node is committed in its own
// transaction, so a crash (kill -9) loses at most the node being written, and the file always
// opens. A fusionmap map carries PRAGMA application_id 'FMAP' and its schema version in
// PRAGMA user_version; any other file is refused with a reason. docs/mapping.md has the schema.
#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "io/rgbd.hpp"
#include "mapping/pose_graph.hpp"

struct sqlite3;

namespace fusionmap::mapping {

inline constexpr int kMapSchemaVersion = 1;

struct StoredNode {
  int id = 0;  ///< 1-based, in creation order.
  double t = 0.0;
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();  ///< Odometry pose.
  RgbdFrame frame;                                               ///< Decoded images (when asked for).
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
  /// or is corrupt is an Error naming the file and why.
  explicit MapDatabase(const std::string& path);
  ~MapDatabase();
  MapDatabase(const MapDatabase&) = delete;
  MapDatabase& operator=(const MapDatabase&) = delete;

  /// Stores a node and the links that end at it, in one transaction. `depth_scale`: units per
  /// metre of the stored 16-bit depth.
  void add_node(int id, double t, const Eigen::Isometry3d& T_map_base, const RgbdFrame& frame, double depth_scale,
                const std::vector<Link>& links_to_it);
  /// Replaces the optimised poses (one per node, in id order), in one transaction.
  void set_optimized(const std::vector<Pose2>& poses);

  /// Nodes in id order; with `images`, their frames decoded (depth in metres).
  std::vector<StoredNode> nodes(bool images) const;
  std::vector<Link> links() const;  ///< Node indices are 0-based (id - 1).
  MapCounts counts() const;
  /// PRAGMA integrity_check's answer ("ok" when sound).
  std::string integrity() const;
  const std::string& path() const { return path_; }

 private:
  void exec(const std::string& sql) const;
  void check_or_create();
  sqlite3* db_ = nullptr;
  std::string path_;
};

}  // namespace fusionmap::mapping
