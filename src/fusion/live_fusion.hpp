#pragma once
// The fusion engine for a live front end, behind a header of plain C++17 types: ROS 1's generated
// message headers do not build as C++20, so fusionmap_node (src/ros/) compiles as C++17 and sees
// only this. By default it reads robot_localization-named parameters (fusion/rl_params.hpp) and
// runs BagFusionStream: the same decoders, engine and results as `fusionmap fuse-bag`. With
// `engine: planar` it runs the planar pipeline of `fusionmap fuse` on the same YAML
// (fusion/live_planar.hpp).
#include <yaml-cpp/yaml.h>

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace fusionmap::fusion {

class LiveFusion {
 public:
  struct Source {
    std::string topic;
    std::string types;  ///< The message types it reads, for logs.
    int queue_size = 10;
    bool nodelay = false;
  };
  /// The filter's estimate at its latest measurement: robot_localization's variable order, P row-major.
  struct Estimate {
    double t = 0.0;
    std::array<double, 15> x{};
    std::array<double, 225> P{};
    std::array<double, 4> q_xyzw{0, 0, 0, 1};  ///< Orientation from roll, pitch, yaw (R = Rz Ry Rx).
  };

  /// Throws ConfigError (fusionmap::Error) naming the key of a bad parameter (ConfigErrors for
  /// several). `node` is the node's full name: relative topics are resolved in its namespace.
  LiveFusion(const YAML::Node& params, const std::string& where, const std::string& node);
  ~LiveFusion();
  LiveFusion(const LiveFusion&) = delete;
  LiveFusion& operator=(const LiveFusion&) = delete;

  const std::vector<Source>& sources() const;
  /// Keys given with a value fusionmap does not honour as robot_localization does, and the
  /// robot_localization defaults taken: one line each, for the log.
  const std::vector<std::string>& warnings() const;
  const std::vector<std::string>& defaults() const;
  double frequency() const;
  const std::string& odom_frame() const;
  const std::string& base_link_frame() const;
  bool publish_tf() const;
  bool publish_map_tf() const;  ///< map -> odom: publish_tf, unless the planar engine leaves it to a mapper.

  /// One serialised message of sources()[source]; throws fusionmap::Error for one that cannot be
  /// read (wrong type, malformed, an anchor not found).
  void push(int source, const std::vector<uint8_t>& data, const std::string& type, const std::string& definition,
            double t_receipt);
  /// One serialised tf2_msgs/TFMessage from /tf_static.
  void add_static_transforms(const std::vector<uint8_t>& data);
  /// The dynamic /tf (the node's tf buffer): the pose of frame `source` in frame `target` at time
  /// t as x y z qx qy qz qw, false when it has none. For pose sources whose frame /tf_static does
  /// not connect to the estimate's world frame.
  using TransformLookup =
      std::function<bool(const std::string& target, const std::string& source, double t, std::array<double, 7>& T)>;
  void set_transform_lookup(TransformLookup f);
  /// The local estimate (odom -> base_link) at its latest measurement; false until it has started.
  bool estimate(Estimate& out) const;

  /// One output at a timer tick at ROS time `now` (fusion/output_policy.hpp decides whether and
  /// at which time): the local estimate, and with absolute sources the global one and
  /// T_map_odom (x y z qx qy qz qw), all at that time. False when nothing is to be published.
  struct Output {
    Estimate odom_base;
    bool has_map = false;
    Estimate map_base;
    std::array<double, 7> T_map_odom{0, 0, 0, 0, 0, 0, 1};
  };
  bool output(double now, Output& out);
  /// Called at each tick with the ROS clock: when it went back (a bag played with --loop, a
  /// simulation reset) and reset_on_time_jump is on, both estimates restart from nothing (the
  /// static transforms are kept). True when it reset.
  bool check_clock(double now);
  /// Sets the pose of base_link: in map_frame for the global estimate, otherwise (odom_frame, or
  /// empty) the local one; x y z qx qy qz qw, with the variances of x y z roll pitch yaw, at time
  /// t. As robot_localization's set_pose. Throws Error for another frame, a non-finite value or
  /// a filter not yet started.
  void set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                const std::array<double, 6>& variances);
  /// Lines for the log since the last call: held messages, stopped inputs, resets.
  std::vector<std::string> take_notices();

  /// One entry of /diagnostics (diagnostic_msgs/DiagnosticStatus's fields).
  struct Status {
    int level = 0;  ///< 0 OK, 1 WARN, 2 ERROR.
    std::string name;
    std::string message;
    std::vector<std::pair<std::string, std::string>> values;
  };
  /// Each source's state at clock time `now` (fusion/source_health.hpp: rate, outcomes, and a
  /// warning when it is silent or mostly gated or late) and the estimates' own.
  std::vector<Status> status(double now) const;
  /// Whether there are absolute sources (ips, range), and so a global estimate and map -> odom.
  bool has_map() const;
  const std::string& map_frame() const;
  /// The frame of the (local) estimate: odom_frame, or map_frame for robot_localization's
  /// map-frame node (world_frame map), whose map -> odom another node's odom -> base_link completes.
  const std::string& world_frame() const;
  /// Lines for the log: counts, mountings, per-source statistics, the final position.
  std::vector<std::string> report() const;

  /// What runs behind it (fusion/live_backend.hpp): robot_localization's 3D model, or with
  /// `engine: planar` the planar pipeline of `fusionmap fuse` (fusion/live_planar.hpp).
  struct Backend;

 private:
  std::unique_ptr<Backend> impl_;
};

}  // namespace fusionmap::fusion
