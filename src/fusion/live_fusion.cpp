#include "fusion/live_fusion.hpp"

#include "fusion/live_backend.hpp"

#include <Eigen/Geometry>

#include <fmt/format.h>

#include <cmath>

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

Eigen::Quaterniond checked_set_pose(double t, const std::array<double, 7>& pose, const std::array<double, 6>& variances) {
  for (double v : pose)
    if (!std::isfinite(v)) throw Error("set_pose: a non-finite pose");
  for (double v : variances)
    if (!std::isfinite(v) || !(v > 0)) throw Error("set_pose: variances must be finite and > 0");
  if (!std::isfinite(t)) throw Error("set_pose: a non-finite stamp");
  const Eigen::Quaterniond q(pose[6], pose[3], pose[4], pose[5]);
  if (!(q.norm() > 1e-6)) throw Error("set_pose: a zero quaternion");
  return q.normalized();
}

bool set_pose_in_map(const std::string& frame, const std::string& world, const std::string& map, bool has_map) {
  const bool in_map = frame == map && has_map;
  if (!in_map && !frame.empty() && frame != world) {
    throw Error(fmt::format("set_pose: frame '{}' is not the frame of an estimate here ({}{})", frame, world,
                            has_map ? ", " + map : ""));
  }
  return in_map;
}

std::string clock_went_back(double last, double now) {
  return fmt::format("the clock went back by {:.3f} s (to {:.3f} s): both estimates restart (reset_on_time_jump)",
                     last - now, now);
}

LiveFusion::Status source_status(const SourceHealth& h) {
  LiveFusion::Status s;
  s.level = static_cast<int>(h.level);
  s.name = "fusionmap_node: " + h.topic;
  s.message = h.message;
  const SensorStats& st = h.stats;
  s.values = {{"rate (Hz)", fmt::format("{:.2f}", h.rate_hz)},
              {"messages", std::to_string(h.messages)},
              {"since the last (s)", h.silent_s < 0 ? "none yet" : fmt::format("{:.3f}", h.silent_s)},
              {"accepted", std::to_string(st.accepted)},
              {"gated", std::to_string(st.rejected_gate)},
              {"too old", std::to_string(st.too_old)},
              {"other", std::to_string(st.rejected_other + st.duplicate + st.time_jump + st.bad_stamp)}};
  return s;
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
bool LiveFusion::publish_map_tf() const { return impl_->publish_map_tf(); }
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
