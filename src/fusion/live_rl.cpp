#include "fusion/live_backend.hpp"

#include <fmt/format.h>

#include <cmath>

#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_stream.hpp"
#include "fusion/output_policy.hpp"
#include "fusion/rep105.hpp"
#include "fusion/rl_params.hpp"
#include "fusion/source_health.hpp"

namespace fusionmap::fusion {

/// The local stream (every source but the absolute ones) gives odom -> base_link; with absolute
/// sources (ips, range), a global stream of every source gives map -> base_link (REP-105,
/// fusion/rep105.hpp). Without them the local stream has every source and there is no global one.
namespace {

struct RlState {
  explicit RlState(RlParams p)
      : params(std::move(p)),
        configs(split_rep105(params.fusion)),
        policy({params.fusion.sensor_timeout, params.node.predict_to_current_time, params.node.max_prediction_s}) {
    restart();
  }
  /// New streams, the static transforms received so far given to them again.
  void restart() {
    const bool dual = splits_rep105(params.fusion);
    local = std::make_unique<BagFusionStream>(dual ? configs.local : params.fusion);
    global = dual ? std::make_unique<BagFusionStream>(configs.global) : nullptr;
    for (BagFusionStream* s : {local.get(), global.get()}) {
      if (!s) continue;
      s->wait_for_mountings(params.node.mounting_wait_s);
      for (const ros::TfMessage& m : statics) s->add_static_transforms(m);
      if (lookup) s->set_transform_lookup(lookup);
    }
    policy.reset();
  }
  RlParams params;
  Rep105Configs configs;
  OutputPolicy policy;
  std::vector<ros::TfMessage> statics;       ///< Every /tf_static message, for a restart.
  TransformLookup lookup;                    ///< The dynamic /tf, when the node gives it.
  std::unique_ptr<BagFusionStream> local;    ///< odom -> base_link.
  std::unique_ptr<BagFusionStream> global;   ///< map -> base_link, with absolute sources.
  double last_clock = -1e300;
  std::vector<std::string> notices;
  std::unique_ptr<SourceHealthMonitor> health;  ///< Every configured source, in sensor order.
};


void fill(const BagFusionStream& s, double t, LiveFusion::Estimate& out) {
  Vec<15> x;
  Mat<15> P;
  s.estimate_at(t, x, P);
  out.t = t;
  for (int i = 0; i < 15; ++i) {
    out.x[i] = x[i];
    for (int j = 0; j < 15; ++j) out.P[15 * i + j] = P(i, j);
  }
  const Eigen::Quaterniond q = quat_from_rpy(out.x[3], out.x[4], out.x[5]);
  out.q_xyzw = {q.x(), q.y(), q.z(), q.w()};
}

/// A stream's counts, mountings, statistics and final position, for the log.
void append_report(const BagFusionStream& stream, std::vector<std::string>& lines) {
  const BagFusionRun r = stream.summary();
  lines.push_back(fmt::format("{} messages fused; {} variances raised to 1e-9; {} IMU parts absent; {} invalid IPS fixes, "
                              "{} of other beacons and {} out-of-limits ranges skipped",
                              r.messages, r.covariance_repairs, r.absent_imu_parts, r.ips_invalid, r.ips_other_address,
                              r.ranges_out_of_limits));
  for (const auto& e : r.extrinsics) {
    lines.push_back(fmt::format("  {} (frame '{}'): mounting from {}", e.sensor, e.frame, e.source));
  }
  if (r.pose_frame_unknown > 0) {
    std::string frames;
    for (const auto& f : r.pose_frames_unknown) frames += (frames.empty() ? "" : ", ") + f;
    lines.push_back(fmt::format("  {} pose messages skipped: their frame ({}) is not connected to the world frame by "
                                "/tf_static",
                                r.pose_frame_unknown, frames));
  }
  for (const auto& s : r.stats) {
    lines.push_back(fmt::format("  {:<36} accepted {:>6}  gated {:>4}  other {:>3}  too old {:>3}  duplicate {:>3}  "
                                "replays {:>5}",
                                s.name, s.accepted, s.rejected_gate, s.rejected_other, s.too_old, s.duplicate,
                                s.replays));
  }
  if (stream.started()) {
    const auto& x = stream.state();
    lines.push_back(fmt::format("final position at t={:.3f} s: ({:.4f}, {:.4f}, {:.4f})", stream.time(), x[0],
                                x[1], x[2]));
  } else {
    lines.push_back(fmt::format("the filter has not started ({} measurements held)", stream.held()));
  }
}

class RlBackend final : public LiveFusion::Backend {
 public:
  RlBackend(const YAML::Node& params, const std::string& where, const std::string& node);
  const std::vector<std::string>& warnings() const override;
  const std::vector<std::string>& defaults() const override;
  double frequency() const override;
  const std::string& odom_frame() const override;
  const std::string& base_link_frame() const override;
  const std::string& map_frame() const override;
  const std::string& world_frame() const override;
  bool publish_tf() const override;
  bool publish_map_tf() const override { return publish_tf(); }
  bool has_map() const override;
  void push(int source, const std::vector<uint8_t>& data, const std::string& type, const std::string& definition,
            double t_receipt) override;
  void add_static_transforms(const std::vector<uint8_t>& data) override;
  void set_transform_lookup(LiveFusion::TransformLookup f) override;
  bool estimate(LiveFusion::Estimate& out) const override;
  bool output(double now, LiveFusion::Output& out) override;
  bool check_clock(double now) override;
  void set_pose(const std::string& frame, double t, const std::array<double, 7>& pose,
                const std::array<double, 6>& variances) override;
  std::vector<std::string> take_notices() override;
  std::vector<LiveFusion::Status> status(double now) const override;
  std::vector<std::string> report() const override;

 private:
  std::unique_ptr<RlState> impl_;
};

}  // namespace

RlBackend::RlBackend(const YAML::Node& params, const std::string& where, const std::string& node)
    : impl_(std::make_unique<RlState>(read_rl_params(params, where, node))) {
  const NodeOptions& n = impl_->params.node;
  // Every configured source, in sensor order: the local stream's first, then the absolute ones
  // (configured_sources puts ips and range last).
  const auto refs = configured_sources(impl_->params.fusion);
  std::vector<std::string> topics;
  for (std::size_t i = 0; i < refs.size(); ++i) {
    sources.push_back({refs[i].source->topic, source_type_names(refs[i].kind), n.queue_size[i], n.nodelay[i]});
    topics.push_back(refs[i].source->topic);
  }
  SourceHealthOptions ho;
  ho.silent_after_s = n.max_prediction_s;
  impl_->health = std::make_unique<SourceHealthMonitor>(topics, ho);
}

const std::vector<std::string>& RlBackend::warnings() const { return impl_->params.warnings; }
const std::vector<std::string>& RlBackend::defaults() const { return impl_->params.defaults; }

double RlBackend::frequency() const { return impl_->params.fusion.frequency; }
const std::string& RlBackend::odom_frame() const { return impl_->params.node.odom_frame; }
const std::string& RlBackend::base_link_frame() const { return impl_->params.fusion.base_link_frame; }
bool RlBackend::publish_tf() const { return impl_->params.node.publish_tf; }

void RlBackend::push(int source, const std::vector<uint8_t>& data, const std::string& type,
                      const std::string& definition, double t_receipt) {
  const SourceMessage msg{data, type, definition, t_receipt};
  impl_->health->received(source, t_receipt);
  if (impl_->global) impl_->global->push(source, msg);
  if (source < static_cast<int>(impl_->local->sources().size())) impl_->local->push(source, msg);
}

void RlBackend::add_static_transforms(const std::vector<uint8_t>& data) {
  const ros::TfMessage m = ros::decode_tf_message(data);
  impl_->statics.push_back(m);
  impl_->local->add_static_transforms(m);
  if (impl_->global) impl_->global->add_static_transforms(m);
}

void RlBackend::set_transform_lookup(LiveFusion::TransformLookup f) {
  impl_->lookup = [f = std::move(f)](const std::string& target, const std::string& source,
                                     double t) -> std::optional<Eigen::Isometry3d> {
    std::array<double, 7> T;
    if (!f(target, source, t, T)) return std::nullopt;
    return Eigen::Isometry3d(Eigen::Translation3d(T[0], T[1], T[2]) * Eigen::Quaterniond(T[6], T[3], T[4], T[5]).normalized());
  };
  for (BagFusionStream* s : {impl_->local.get(), impl_->global.get()}) {
    if (s) s->set_transform_lookup(impl_->lookup);
  }
}

bool RlBackend::estimate(LiveFusion::Estimate& out) const {
  const BagFusionStream& s = *impl_->local;
  if (!s.started()) return false;
  fill(s, s.time(), out);
  return true;
}

bool RlBackend::has_map() const { return impl_->global != nullptr; }

bool RlBackend::output(double now, LiveFusion::Output& out) {
  const BagFusionStream& local = *impl_->local;
  if (!local.started()) return false;
  const bool map = impl_->global && impl_->global->started();
  // Both estimates at the later of their times, so that the two poses are of the same instant.
  const double t_filter = map ? std::max(local.time(), impl_->global->time()) : local.time();
  const std::optional<double> t = impl_->policy.at(t_filter, now);
  if (auto n = impl_->policy.take_notice()) impl_->notices.push_back(*n);
  if (!t) return false;
  fill(local, *t, out.odom_base);
  out.has_map = map;
  if (map) {
    fill(*impl_->global, *t, out.map_base);
    out.T_map_odom = map_odom_of(out.map_base, out.odom_base);
  }
  return true;
}

bool RlBackend::check_clock(double now) {
  const double last = impl_->last_clock;
  impl_->last_clock = now;
  if (!(now < last - 1e-3) || !impl_->params.node.reset_on_time_jump) return false;
  impl_->restart();
  impl_->health->reset();
  impl_->notices.push_back(clock_went_back(last, now));
  return true;
}

void RlBackend::set_pose(const std::string& frame, double t, const std::array<double, 7>& pose_q,
                          const std::array<double, 6>& variances) {
  const Eigen::Quaterniond q = checked_set_pose(t, pose_q, variances);
  const Eigen::Vector3d rpy = rpy_from_quat(q);
  const std::array<double, 6> pose{pose_q[0], pose_q[1], pose_q[2], rpy.x(), rpy.y(), rpy.z()};
  const bool map = set_pose_in_map(frame, impl_->params.fusion.world_frame, impl_->params.fusion.map_frame,
                                   impl_->global != nullptr);
  Measurement m;
  m.t = m.t_arrival = t;
  m.kind = MeasKind::kReset;
  m.z.resize(6);
  m.R = MeasMat::Zero(6, 6);
  for (int i = 0; i < 6; ++i) {
    m.index[i] = kRlX + i;
    m.z[i] = pose[i];
    m.R(i, i) = variances[i];
  }
  (map ? *impl_->global : *impl_->local).apply(m);
  impl_->policy.reset();
  impl_->notices.push_back(fmt::format("set_pose: the {} estimate is at ({:.3f}, {:.3f}, {:.3f}), yaw {:.3f} rad, "
                                       "from t = {:.3f} s",
                                       map ? "map" : "odom", pose[0], pose[1], pose[2], pose[5], t));
}

std::vector<LiveFusion::Status> RlBackend::status(double now) const {
  // The local estimate's statistics for its sources; the global one's for the absolute ones.
  std::vector<SensorStats> stats = impl_->local->summary().stats;
  if (impl_->global) {
    const std::vector<SensorStats> g = impl_->global->summary().stats;
    for (std::size_t i = stats.size(); i < g.size(); ++i) stats.push_back(g[i]);
  }
  std::vector<LiveFusion::Status> out;
  for (const SourceHealth& h : impl_->health->report(now, stats)) out.push_back(source_status(h));
  for (const BagFusionStream* st : {impl_->local.get(), impl_->global.get()}) {
    if (!st) continue;
    LiveFusion::Status s;
    const bool map = st == impl_->global.get() || impl_->params.fusion.world_frame == impl_->params.fusion.map_frame;
    s.name = fmt::format("fusionmap_node: {} estimate", map ? "map" : "odom");
    if (st->started()) {
      s.message = fmt::format("at t = {:.3f} s", st->time());
      s.values = {{"time (s)", fmt::format("{:.3f}", st->time())},
                  {"behind the clock (s)", fmt::format("{:.3f}", now - st->time())}};
      const std::vector<HealthEvent>& failures = st->health_report().events;
      if (!st->healthy()) {
        s.level = 2;  // ERROR: the state checks fail now (fusion/health.hpp).
        s.message = fmt::format("unhealthy at t = {:.3f} s: {}", st->time(), st->health_detail());
      } else if (!failures.empty()) {
        s.level = 1;  // WARN: healthy again, after failures.
        s.message = fmt::format("at t = {:.3f} s; {} health failures so far, the last at t = {:.3f} s: {}", st->time(),
                                failures.size(), failures.back().t, failures.back().detail);
      }
      s.values.push_back({"health failures", fmt::format("{}", failures.size())});
    } else {
      s.level = 1;
      s.message = fmt::format("not started: {} measurements held", st->held());
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<std::string> RlBackend::take_notices() {
  for (BagFusionStream* s : {impl_->local.get(), impl_->global.get()}) {
    if (!s) continue;
    for (std::string& n : s->take_notices()) {
      impl_->notices.push_back((impl_->global ? (s == impl_->global.get() ? "map estimate: " : "odom estimate: ")
                                              : "") + n);
    }
  }
  std::vector<std::string> out;
  out.swap(impl_->notices);
  return out;
}

const std::string& RlBackend::map_frame() const { return impl_->params.fusion.map_frame; }
const std::string& RlBackend::world_frame() const { return impl_->params.fusion.world_frame; }

std::vector<std::string> RlBackend::report() const {
  std::vector<std::string> lines;
  if (impl_->global) {
    lines.push_back(fmt::format("local estimate ({} -> {}, every source but ips and range):",
                                impl_->params.node.odom_frame, impl_->params.fusion.base_link_frame));
  }
  append_report(*impl_->local, lines);
  if (impl_->global) {
    lines.push_back(fmt::format("global estimate ({} -> {}, every source):", impl_->params.fusion.map_frame,
                                impl_->params.fusion.base_link_frame));
    append_report(*impl_->global, lines);
  }
  return lines;
}

std::unique_ptr<LiveFusion::Backend> make_rl_backend(const YAML::Node& params, const std::string& where,
                                                    const std::string& node) {
  return std::make_unique<RlBackend>(params, where, node);
}

}  // namespace fusionmap::fusion
