#pragma once
// The mapper on a live robot (what fusionmap_mapper_node drives): RGB-D frames and the
// odometry arrive as messages, each on its own. A frame waits until the odometry has passed its
// stamp (or `odometry_wait_s` of newer frames has gone by), then goes through the same policy as
// `fusionmap map` (mapping/mapper.hpp, offer_frame): the detection rate, which follows the
// odometry's measured rate when nodes.detection_rate_hz is 0, the update thresholds, the prior
// from the odometry's covariance, proximity and appearance links. The graph is optimised at each
// update that added a loop or proximity link (warm-started), and the map's correction of the
// odometry at the newest node is what the node publishes as map -> odom.
#include <Eigen/Geometry>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "io/calibration.hpp"
#include "io/rgbd.hpp"
#include "mapping/map_database.hpp"
#include "mapping/mapper.hpp"

namespace fusionmap::mapping {

struct LiveMapperOptions {
  /// A frame waits for an odometry pose at or after its stamp this long (measured in newer
  /// frames' stamps); after that it is offered with what there is (none: counted as no pose), s.
  double odometry_wait_s = 0.5;
  /// Odometry poses needed to measure its rate before the first node (detection rate auto).
  int rate_poses = 10;
  /// Frames held at most while waiting for the odometry; older ones are dropped and counted.
  int max_held_frames = 30;
};

class LiveMapper {
 public:
  LiveMapper(const CameraIntrinsics& K, const Calibration& calib, const MapperOptions& opt, MapDatabase* db = nullptr,
             LiveMapperOptions live = {});

  /// The odometry's pose of base_link at t in its world frame, with its (x, y, yaw) covariance
  /// when it has one. Stamps must increase (an Error otherwise).
  void add_odometry(double t, const Eigen::Isometry3d& T_world_base, const Eigen::Matrix3d* covariance);
  /// A decoded frame (colour BGR, depth in metres, as RgbdFrame), held until the odometry covers it.
  void add_frame(RgbdFrame frame);

  struct Update {
    int nodes = 0;          ///< Nodes made.
    int closures = 0;       ///< Loop and proximity links found.
    bool optimised = false; ///< The graph was optimised (a closure was found).
  };
  /// Offers the held frames the odometry now covers, and optimises after a closure.
  Update update();
  /// Offers every held frame and optimises: the end of a run.
  void finish();
  /// Optimises now (a save); nothing before the first node.
  void optimise();

  /// The newest node's stamp and its map pose (optimised where the graph has been, else its
  /// odometry pose carried by the last correction). None before the first node.
  struct Anchor {
    double t = 0.0;
    Eigen::Isometry3d T_map_base = Eigen::Isometry3d::Identity();
    Eigen::Isometry3d T_world_base = Eigen::Isometry3d::Identity();  ///< Its odometry pose.
  };
  std::optional<Anchor> anchor() const;

  /// Every node's pose in the map (optimised where available), in node order.
  std::vector<Eigen::Isometry3d> poses() const;
  /// The occupancy grid of every node at poses().
  GlobalGrid grid() const;
  /// The assembled cloud at poses() (nodes in long-term memory rebuilt from the database).
  Cloud cloud() const;

  bool started() const { return mapper_ != nullptr; }
  /// Throws Error before the first node's mapper exists (no odometry rate yet).
  const MapRun& run() const;
  long dropped_frames() const { return dropped_; }  ///< Frames dropped while too many were held.
  double detection_rate_hz() const { return rate_hz_; }

 private:
  CameraIntrinsics K_;
  Calibration calib_;
  MapperOptions opt_;
  MapDatabase* db_;
  LiveMapperOptions live_;
  std::unique_ptr<OdometrySource> odom_;
  Trajectory first_poses_;                       ///< Before the source exists (it needs 2).
  std::vector<StampedCovariance> first_covariances_;
  std::unique_ptr<Mapper> mapper_;
  std::deque<RgbdFrame> held_;
  long dropped_ = 0;
  double rate_hz_ = 0.0;
  std::size_t links_seen_ = 0;  ///< Links in the graph at the last update.

  bool ready_for(const RgbdFrame& f) const;
  /// Creates the mapper once the odometry's rate is known (or fixed by the options).
  bool start();
  int closures_since(std::size_t first_link) const;
};

}  // namespace fusionmap::mapping
