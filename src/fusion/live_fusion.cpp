#include "fusion/live_fusion.hpp"

#include "fusion/live_backend.hpp"

#include <Eigen/Geometry>

#include "core/error.hpp"

namespace fusionmap::fusion {

namespace {
Eigen::Isometry3d pose_of(const LiveFusion::Estimate& e) {
  return Eigen::Translation3d(e.x[0], e.x[1], e.x[2]) *
         Eigen::Quaterniond(e.q_xyzw[3], e.q_xyzw[0], e.q_xyzw[1], e.q_xyzw[2]);
}

/// The `engine` parameter: robot_localization (the default) or planar.
bool planar_engine(const YAML::Node& params, const std::string& where) {
  const YAML::Node e = params.IsMap() ? params["engine"] : YAML::Node();
  if (!e) return false;
  const std::string v = e.IsScalar() ? e.as<std::string>() : std::string();
  if (v != "planar" && v != "robot_localization") {
    throw ConfigError(where, "engine", "must be robot_localization (the default) or planar, not '" + v + "'");
  }
  return v == "planar";
}
}  // namespace

std::array<double, 7> map_odom_of(const LiveFusion::Estimate& map_base, const LiveFusion::Estimate& odom_base) {
  const Eigen::Isometry3d T = pose_of(map_base) * pose_of(odom_base).inverse();
  const Eigen::Quaterniond q(T.linear());
  return {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()};
}

LiveFusion::LiveFusion(const YAML::Node& params, const std::string& where, const std::string& node)
    : impl_(planar_engine(params, where) ? make_planar_backend(params, where, node) : make_rl_backend(params, where, node)) {}

LiveFusion::~LiveFusion() = default;

const std::vector<LiveFusion::Source>& LiveFusion::sources() const { return impl_->sources; }
const std::vector<std::string>& LiveFusion::warnings() const { return impl_->warnings(); }
const std::vector<std::string>& LiveFusion::defaults() const { return impl_->defaults(); }
double LiveFusion::frequency() const { return impl_->frequency(); }
const std::string& LiveFusion::odom_frame() const { return impl_->odom_frame(); }
const std::string& LiveFusion::base_link_frame() const { return impl_->base_link_frame(); }
const std::string& LiveFusion::map_frame() const { return impl_->map_frame(); }
const std::string& LiveFusion::world_frame() const { return impl_->world_frame(); }
bool LiveFusion::publish_tf() const { return impl_->publish_tf(); }
bool LiveFusion::has_map() const { return impl_->has_map(); }

void LiveFusion::push(int source, const std::vector<uint8_t>& data, const std::string& type,
                      const std::string& definition, double t_receipt) {
  impl_->push(source, data, type, definition, t_receipt);
}
void LiveFusion::add_static_transforms(const std::vector<uint8_t>& data) { impl_->add_static_transforms(data); }
void LiveFusion::set_transform_lookup(TransformLookup f) { impl_->set_transform_lookup(std::move(f)); }
bool LiveFusion::estimate(Estimate& out) const { return impl_->estimate(out); }
bool LiveFusion::output(double now, Output& out) { return impl_->output(now, out); }
bool LiveFusion::check_clock(double now) { return impl_->check_clock(now); }
void LiveFusion::set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                          const std::array<double, 6>& variances) {
  impl_->set_pose(frame, t, pose, variances);
}
std::vector<std::string> LiveFusion::take_notices() { return impl_->take_notices(); }
std::vector<LiveFusion::Status> LiveFusion::status(double now) const { return impl_->status(now); }
std::vector<std::string> LiveFusion::report() const { return impl_->report(); }

}  // namespace fusionmap::fusion
