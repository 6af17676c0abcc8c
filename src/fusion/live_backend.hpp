#pragma once
// The engines behind LiveFusion (fusion/live_fusion.hpp), one interface: LiveFusion forwards each
// call. Not seen by the ROS node, so it may use the library's C++20 types.
#include <memory>

#include <Eigen/Geometry>

#include "fusion/live_fusion.hpp"
#include "fusion/source_health.hpp"

namespace fusionmap::fusion {

struct LiveFusion::Backend {
  virtual ~Backend() = default;
  std::vector<Source> sources;

  virtual const std::vector<std::string>& warnings() const = 0;
  virtual const std::vector<std::string>& defaults() const = 0;
  virtual double frequency() const = 0;
  virtual const std::string& odom_frame() const = 0;
  virtual const std::string& base_link_frame() const = 0;
  virtual const std::string& map_frame() const = 0;
  virtual const std::string& world_frame() const = 0;
  virtual bool publish_tf() const = 0;
  virtual bool publish_map_tf() const = 0;  ///< map -> odom (the estimate with absolute sources).
  virtual bool has_map() const = 0;
  virtual void push(int source, const std::vector<uint8_t>& data, const std::string& type, const std::string& definition,
                    double t_receipt) = 0;
  virtual void add_static_transforms(const std::vector<uint8_t>& data) = 0;
  virtual void set_transform_lookup(TransformLookup f) = 0;
  virtual bool estimate(Estimate& out) const = 0;
  virtual bool output(double now, Output& out) = 0;
  virtual bool check_clock(double now) = 0;
  virtual void set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                        const std::array<double, 6>& variances) = 0;
  virtual std::vector<std::string> take_notices() = 0;
  virtual std::vector<Status> status(double now) const = 0;
  virtual std::vector<std::string> report() const = 0;
};

/// set_pose's arguments checked (finite pose, stamp and variances > 0, a non-zero quaternion);
/// returns the orientation, normalised. Throws Error saying what is wrong.
Eigen::Quaterniond checked_set_pose(double t, const std::array<double, 7>& pose, const std::array<double, 6>& variances);
/// Whether set_pose's frame names the map estimate (true) or the world one (false: `world`, or
/// empty); throws Error for any other frame. `has_map`: there is a map estimate.
bool set_pose_in_map(const std::string& frame, const std::string& world, const std::string& map, bool has_map);
/// The notice for a clock that went back from `last` to `now` (both estimates restart).
std::string clock_went_back(double last, double now);
/// One source's /diagnostics entry from its health (fusion/source_health.hpp).
LiveFusion::Status source_status(const SourceHealth& h);

/// T_map_odom = T_map_base T_odom_base^-1, as x y z qx qy qz qw (REP-105's map -> odom).
std::array<double, 7> map_odom_of(const LiveFusion::Estimate& map_base, const LiveFusion::Estimate& odom_base);

/// robot_localization's parameters and 3D model (fusion/live_rl.cpp).
std::unique_ptr<LiveFusion::Backend> make_rl_backend(const YAML::Node& params, const std::string& where,
                                                    const std::string& node);
/// `engine: planar`: the planar pipeline of `fusionmap fuse` (fusion/live_planar.hpp).
std::unique_ptr<LiveFusion::Backend> make_planar_backend(const YAML::Node& params, const std::string& where,
                                                        const std::string& node);

}  // namespace fusionmap::fusion
