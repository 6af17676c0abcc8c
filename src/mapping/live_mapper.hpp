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
  /// Localization against the map in the database (required; it is not written): no node is
  /// made; at the detection rate a frame is registered to the map as a loop closure would be
  /// (Mapper::localize), near the odometry carried by the last correction or anywhere by its
  /// visual words, and a registration sets the map's correction of the odometry.
  bool localization = false;
  /// Which registrations set the correction. Two agree when they put the robot within
  /// confirm_distance_m (plus confirm_drift of the odometry's distance between them) and
  /// confirm_angle_rad of each other. Before the first correction, a registration needs one other
  /// of the last confirm_window_s that agrees with it. After it, one that agrees with the current
  /// correction is taken; one that does not needs confirm_jump others of the window that agree
  /// with it (a place that looks like another, seen from a few frames, does not move the robot).
  double confirm_window_s = 3.0;
  double confirm_distance_m = 0.15;
  double confirm_angle_rad = 0.1;
  double confirm_drift = 0.1;
  int confirm_jump = 3;
  /// A registration whose own std (Relocalization::covariance) is above these is not used: the
  /// ill-posed ones (a wall seen from far and aside, 20-odd inliers) are 0.1 m and 2-4 deg there,
  /// and off by metres.
  double max_registration_std_m = 0.03;
  double max_registration_std_rad = 0.02;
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
    bool relocalized = false;  ///< Localization: a frame was registered to the map.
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
  long localization_tries() const { return tries_; }  ///< Localization: frames registered or tried.
  long relocalizations() const { return relocalized_; }
  long unconfirmed() const { return unconfirmed_; }  ///< Localization: registrations no other one agreed with.
  long ill_posed() const { return ill_posed_; }      ///< Localization: registrations above the std bounds.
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
  // Localization mode: the last registration, and the odometry's correction it gives.
  std::optional<Anchor> located_;
  Eigen::Isometry3d correction_ = Eigen::Isometry3d::Identity();
  double last_try_t_ = -1e300;
  long tries_ = 0, relocalized_ = 0, unconfirmed_ = 0, ill_posed_ = 0;
  /// The latest registrations: stamp, the frame's map pose and its odometry pose.
  struct Registration {
    double t;
    Eigen::Isometry3d T_map_base, T_world_base;
  };
  std::deque<Registration> recent_;
  /// Whether the correction `c` puts the robot at `now` where registration `r` did.
  bool agrees(const Eigen::Isometry3d& c, const Registration& now, const Registration& r) const;
  bool localize(RgbdFrame f);

  bool ready_for(const RgbdFrame& f) const;
  /// Creates the mapper once the odometry's rate is known (or fixed by the options); at the end
  /// of a run, with the rate of whatever odometry there is.
  bool start(bool with_what_there_is = false);
  int closures_since(std::size_t first_link) const;
};

}  // namespace fusionmap::mapping
