#pragma once
// The RGB-D mapper's front end: frames become nodes at the detection rate (mapping/
// node_selector.hpp) at the odometry's pose for their stamp; each node keeps its decimated
// cloud and local occupancy grid in base_link, so the map can be re-assembled at other poses.
// Each node is linked to the previous one by odometry and, by proximity detection and by visual
// words (mapping/vocabulary.hpp), both verified with PnP, to older nodes it sees again
// (mapping/loop_closure.hpp); the graph is optimised after the last node (mapping/pose_graph.hpp).
// Memory as RTAB-Map has it: short-term memory (the newest stm_seconds, not searched), working
// memory (searched) and long-term memory, the database: when an update is slower than
// memory.time_threshold_ms, the nodes with the fewest loop links, oldest first, leave working
// memory, keeping only their pose, links and local grid in RAM; a proximity candidate or a loop
// closure's neighbour in long-term memory is brought back (memory.max_retrieved per update).
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "io/calibration.hpp"
#include "io/rgbd.hpp"
#include "mapping/map_database.hpp"
#include "mapping/mapper_options.hpp"
#include "mapping/node_selector.hpp"
#include "mapping/occupancy_grid.hpp"
#include "mapping/odometry_source.hpp"
#include "mapping/point_cloud.hpp"
#include "mapping/pose_graph.hpp"
#include "mapping/vocabulary.hpp"
#include "vo/features.hpp"

namespace fusionmap::mapping {

struct MapNode {
  int id = 0;
  double t = 0.0;                                            ///< Stamp of its frame, s.
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();  ///< Odometry pose at t.
  Cloud cloud_in_base;                                       ///< Decimated, depth-limited, in base_link.
  LocalGrid grid;
  FrameFeatures features;                                    ///< ORB keypoints with 3D points, for links.
  bool has_covariance = false;                               ///< The odometry's covariance is known here:
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();      ///< x, y, yaw, for the node's absolute prior.
  /// False: in long-term memory (the database); cloud, features and words are not in RAM.
  bool in_working_memory = true;
  std::vector<int> words;                                    ///< Its visual words (in working memory).
  int loop_links = 0;                                        ///< Loop and proximity links at it: its weight.
  long cloud_points = 0;                                     ///< Points of its cloud (also when in LTM).
  double last_used_t = -1e300;  ///< When it was last retrieved or linked to: as recent as STM for that long.
};

/// A deque, not a vector: growing it never moves the nodes (cv::Mat's move is not noexcept, so a
/// vector copied every node's cloud and features when it grew: 1.2 s at 4,500 nodes).
using NodeList = std::deque<MapNode>;

struct MapRun {
  NodeList nodes;
  double detection_rate_hz = 0.0;  ///< The rate used (auto: the odometry's measured rate).
  bool rate_is_auto = false;
  int frames = 0;                  ///< Frames in the sequence.
  int too_soon = 0;                ///< Dropped by the detection rate.
  int not_moved = 0;               ///< Dropped by the linear / angular update thresholds.
  int no_pose = 0;                 ///< No odometry pose within max_pose_gap_s of the frame.
  int heading_unknown = 0;         ///< Odometry heading std above max_heading_std_rad.
  int priors = 0;                  ///< Absolute priors in the graph (nodes, with the odometry's covariance).
  int relative_links = 0;          ///< Odometry links weighted by the odometry's relative-motion covariance,
  int unknown_motion_links = 0;    ///< of which these span rows without one (weighted as unknown motion).
  double first_no_pose_t = 0.0;    ///< Stamp of the first such frame, for the report.
  int bad_frames = 0;              ///< Unreadable frames (counted with reasons, skipped).
  std::vector<std::string> bad_frame_reasons;
  std::vector<double> update_ms;   ///< Per node: load, cloud, local grid, features and link search, ms.
  std::vector<Link> links;         ///< Odometry links, then verified proximity links as found.
  int proximity_tried = 0;         ///< Candidates verified by PnP.
  int loop_tried = 0;              ///< Appearance hypotheses verified by PnP.
  int vocabulary_words = 0;        ///< Words in the vocabulary at the end.
  double words_ms = 0.0;           ///< Total time quantising and scoring visual words, ms.
  double verify_ms = 0.0;          ///< Total time verifying appearance hypotheses by PnP, ms.
  int resumed_nodes = 0;           ///< Nodes loaded from the database before this run's frames.
  int transferred = 0;             ///< Moves from working to long-term memory.
  int retrieved = 0;               ///< Moves back.
  std::vector<int> working_memory; ///< Per update: nodes in working memory (STM included) after it.
  GraphResult graph;               ///< The optimised poses (one per node) and rejected links.
  double optimize_ms = 0.0;
  long raw_points() const;         ///< Points of all node clouds before the voxel filter (LTM included).
  int links_of(LinkType t) const;
  /// The optimised pose of node i: the graph's x, y, yaw with the odometry's z, roll and pitch.
  Eigen::Isometry3d optimized_pose(std::size_t i) const;
};

/// A frame registered against the map without making a node (localization mode).
struct Relocalization {
  bool ok = false;
  int node = -1;               ///< The map node it was registered to.
  int inliers = 0;
  bool by_appearance = false;  ///< Found by the visual words (else by proximity to the guess).
  int tried = 0;               ///< Candidates verified by PnP.
  /// The frame's base_link in the map: the node's optimised pose and the registration (planar).
  Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
  /// The registration's covariance (x, y, yaw): PnP's, the depth errors' and the calibration's
  /// (loop_closure.hpp). Over-confident as a weight, it still tells a well-posed registration
  /// (mm) from an ill-posed one (a far, wide-baseline view: 0.1 m, degrees).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
};

/// The mapper, one frame at a time (what run_mapper and a live robot drive): consider() says
/// whether the frame at t would make a node, add_node() makes it from the decoded frame, and
/// finish() optimises the graph. With a database, each node is committed as it is made (flushed to
/// the disk at once or not, as opt.database.synchronous says), and a database that already holds
/// nodes is continued (its nodes rebuilt from the stored images).
class Mapper {
 public:
  /// `localization`: against the map in `db` (required), which is not written: no node is made
  /// (add_node throws), and frames are registered with localize().
  Mapper(const CameraIntrinsics& K, const Calibration& calib, double rate_hz, const MapperOptions& opt,
         MapDatabase* db = nullptr, bool localization = false);
  /// Decides on the frame at t (heading_std < 0: unknown). Counts the frames it drops.
  FrameDecision consider(double t, const Eigen::Isometry3d& T_map_base, double heading_std);
  /// Makes the node that consider() accepted. `covariance`: the odometry's (x, y, yaw), or nullptr.
  /// `link_covariance`: the covariance of the odometry's motion since the previous node (the
  /// filter's cross-covariance gives it), or nullptr for the configured stand-in.
  void add_node(double t, const Eigen::Isometry3d& T_map_base, const RgbdFrame& frame, const Eigen::Matrix3d* covariance,
                const Eigen::Matrix3d* link_covariance = nullptr);
  /// Optimises the graph (absolute priors where nodes have a covariance) and stores the result.
  void finish();
  /// The same, at any time (a live map, at each closure): warm-started from the last result,
  /// the newer nodes carried there by its correction. Every loop link is judged again.
  void optimise();
  MapRun& run() { return run_; }
  const MapRun& run() const { return run_; }
  /// Stamp of the last node (-inf when none): frames up to it were seen before a continuation.
  double last_node_t() const { return run_.nodes.empty() ? -1e300 : run_.nodes.back().t; }
  /// A new session in a continued map: its stamps restart (a new recording). Its first node has
  /// no odometry link to the map's last one, and its odometry frame is its own: it joins the
  /// map when a loop closure links it (proximity search stays within the session unless the
  /// odometry has absolute priors, i.e. shares the map frame). Stored in the map's meta table.
  void begin_session();
  /// Localization mode: the frame registered against the map, as a loop closure would be, and
  /// nothing added to it (mapping/mapper_localize.cpp).
  Relocalization localize(const RgbdFrame& f, const std::optional<Eigen::Isometry3d>& T_map_base_guess);
  /// The first node of each session (0 for the first).
  const std::vector<int>& session_starts() const { return session_starts_; }
  int working_memory_size() const { return in_working_memory_; }
  const MapperOptions& options() const { return opt_; }

 private:
  CameraIntrinsics K_;
  Calibration calib_;
  MapperOptions opt_;
  MapDatabase* db_;
  bool localization_ = false;  ///< Against the map: nothing is added or written.
  NodeSelector selector_;
  VoOptions vo_;
  FeatureExtractor extractor_;
  Vocabulary vocabulary_;
  std::vector<Pose2> planar_;   ///< Every node's planar odometry pose, for proximity search.
  std::vector<double> stamps_;  ///< Every node's stamp on the mapper's clock (sessions one after another), in time order.
  std::vector<int> session_starts_{0};  ///< First node of each session.
  std::vector<int> session_of_;         ///< Each node's session.
  double session_offset_ = 0.0;         ///< This session's stamps to the mapper's clock, s.
  bool pending_offset_ = false;         ///< A new session's offset, set at its first frame.
  std::vector<bool> indexed_in_ltm_;    ///< Nodes in long-term memory whose words are in the index (begin_session).
  MapRun run_;
  int in_working_memory_ = 0;
  int retrievals_left_ = 0;  ///< In this update.

  void link_by_proximity(int newest);
  void link_by_appearance(int newest, std::size_t first_new_link);
  /// Brings node i back from long-term memory (false: no budget left this update, or no database).
  bool retrieve(int i);
  void transfer(int i);
  /// After an update that took `update_ms`: moves nodes to long-term memory as configured.
  void manage_memory(double update_ms, double t_now);
  /// First nodes of the sessions no link joins to the first session (held fixed without priors).
  std::vector<int> unjoined_sessions() const;
  /// A verified link to node j: counts its weight and retrieves its time neighbours from LTM.
  void linked_to(int j);
  /// Puts the words of the nodes in long-term memory into the index (a new session, localization).
  void index_long_term_nodes();
};

/// One frame offered to the mapper at its odometry pose at t: a node when the detection rate and
/// the update thresholds let it through, with the odometry's covariance as its prior and its
/// relative-motion covariance on the link. `load` decodes the frame only then, and returns why it
/// cannot make a node (empty: it can; else counted as a bad frame). run_mapper and LiveMapper both
/// take frames through this. True when a node was made.
bool offer_frame(Mapper& mapper, const OdometrySource& odom, double t, const std::function<std::string(RgbdFrame&)>& load);

/// Runs the mapper over a sequence. `progress(done, total)` is called now and then. With a
/// database, each node is committed as it is made, and a database that already holds nodes is
/// continued: its nodes and links are loaded (clouds, grids and features rebuilt from the stored
/// images) and only frames after its last node are taken.
MapRun run_mapper(const RgbdSequence& seq, const Calibration& calib, const OdometrySource& odom,
                  const MapperOptions& opt, const std::function<void(int, int)>& progress = {},
                  MapDatabase* db = nullptr);

/// The nodes' clouds at the given poses (one per node), voxel-filtered as configured. Every node
/// must be in working memory (an Error names the first that is not).
Cloud assemble_cloud(const NodeList& nodes, const std::vector<Eigen::Isometry3d>& poses,
                     const CloudOptions& opt);
/// The same, with the clouds of nodes in long-term memory rebuilt from the database one at a time.
Cloud assemble_cloud(const NodeList& nodes, const std::vector<Eigen::Isometry3d>& poses, const CloudOptions& opt,
                     const MapDatabase& db, const CameraIntrinsics& K, const Eigen::Isometry3d& T_base_camera);

/// T with its x, y and yaw replaced by g's (z, roll and pitch kept): a node's optimised pose.
Eigen::Isometry3d with_planar_pose(const Eigen::Isometry3d& T, const Pose2& g);

/// The nodes' odometry poses.
std::vector<Eigen::Isometry3d> node_poses(const NodeList& nodes);
/// The nodes' optimised poses.
std::vector<Eigen::Isometry3d> optimized_poses(const MapRun& run);

}  // namespace fusionmap::mapping
