#include "fusion/live_fusion.hpp"

#include <fmt/format.h>

#include "core/angles.hpp"
#include "fusion/bag_stream.hpp"
#include "fusion/rep105.hpp"
#include "fusion/rl_params.hpp"

namespace fusionmap::fusion {

/// The local stream (every source but the absolute ones) gives odom -> base_link; with absolute
/// sources (ips, range), a global stream of every source gives map -> base_link (REP-105,
/// fusion/rep105.hpp). Without them the local stream has every source and there is no global one.
struct LiveFusion::Impl {
  explicit Impl(RlParams p)
      : params(std::move(p)),
        configs(split_rep105(params.fusion, params.fusion.map_frame)),
        stream(has_absolute_sources(params.fusion) ? configs.local : params.fusion) {
    if (has_absolute_sources(params.fusion)) global = std::make_unique<BagFusionStream>(configs.global);
  }
  RlParams params;
  Rep105Configs configs;
  BagFusionStream stream;                   ///< Local: odom -> base_link.
  std::unique_ptr<BagFusionStream> global;  ///< map -> base_link, with absolute sources.
};

namespace {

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

Eigen::Isometry3d pose_of(const LiveFusion::Estimate& e) {
  return Eigen::Translation3d(e.x[0], e.x[1], e.x[2]) *
         Eigen::Quaterniond(e.q_xyzw[3], e.q_xyzw[0], e.q_xyzw[1], e.q_xyzw[2]);
}

/// A stream's counts, mountings, statistics and final position, for the log.
void append_report(const BagFusionStream& stream, std::vector<std::string>& lines) {
  const BagFusionRun r = stream.summary();
  lines.push_back(fmt::format("{} messages fused; {} variances raised to 1e-9; {} IMU parts absent; {} invalid IPS fixes "
                              "and {} out-of-limits ranges skipped",
                              r.messages, r.covariance_repairs, r.absent_imu_parts, r.ips_invalid,
                              r.ranges_out_of_limits));
  for (const auto& e : r.extrinsics) {
    lines.push_back(fmt::format("  {} (frame '{}'): mounting from {}", e.sensor, e.frame, e.source));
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

}  // namespace

LiveFusion::LiveFusion(const YAML::Node& params, const std::string& where, const std::string& node)
    : impl_(std::make_unique<Impl>(read_rl_params(params, where, node))) {
  const NodeOptions& n = impl_->params.node;
  // Every configured source, in sensor order: the local stream's first, then the absolute ones
  // (configured_sources puts ips and range last).
  const auto refs = configured_sources(impl_->params.fusion);
  for (std::size_t i = 0; i < refs.size(); ++i) {
    sources_.push_back({refs[i].source->topic, source_type_names(refs[i].kind), n.queue_size[i], n.nodelay[i]});
  }
}

const std::vector<std::string>& LiveFusion::warnings() const { return impl_->params.warnings; }
const std::vector<std::string>& LiveFusion::defaults() const { return impl_->params.defaults; }

LiveFusion::~LiveFusion() = default;

double LiveFusion::frequency() const { return impl_->params.fusion.frequency; }
const std::string& LiveFusion::odom_frame() const { return impl_->params.node.odom_frame; }
const std::string& LiveFusion::base_link_frame() const { return impl_->params.fusion.base_link_frame; }
bool LiveFusion::publish_tf() const { return impl_->params.node.publish_tf; }

void LiveFusion::push(int source, const std::vector<uint8_t>& data, const std::string& type,
                      const std::string& definition, double t_receipt) {
  const SourceMessage msg{data, type, definition, t_receipt};
  if (impl_->global) impl_->global->push(source, msg);
  if (source < static_cast<int>(impl_->stream.sources().size())) impl_->stream.push(source, msg);
}

void LiveFusion::add_static_transforms(const std::vector<uint8_t>& data) {
  const ros::TfMessage m = ros::decode_tf_message(data);
  impl_->stream.add_static_transforms(m);
  if (impl_->global) impl_->global->add_static_transforms(m);
}

bool LiveFusion::estimate(Estimate& out) const {
  const BagFusionStream& s = impl_->stream;
  if (!s.started()) return false;
  fill(s, s.time(), out);
  return true;
}

bool LiveFusion::has_map() const { return impl_->global != nullptr; }

bool LiveFusion::map_to_odom(Estimate& map_base, std::array<double, 7>& T_map_odom) const {
  const BagFusionStream& local = impl_->stream;
  if (!impl_->global || !impl_->global->started() || !local.started()) return false;
  // Both at the later of their times, so that the two poses are of the same instant.
  const double t = std::max(local.time(), impl_->global->time());
  Estimate odom_base;
  fill(local, t, odom_base);
  fill(*impl_->global, t, map_base);
  const Eigen::Isometry3d T = pose_of(map_base) * pose_of(odom_base).inverse();
  const Eigen::Quaterniond q(T.linear());
  T_map_odom = {T.translation().x(), T.translation().y(), T.translation().z(), q.x(), q.y(), q.z(), q.w()};
  return true;
}

const std::string& LiveFusion::map_frame() const { return impl_->params.fusion.map_frame; }

std::vector<std::string> LiveFusion::report() const {
  std::vector<std::string> lines;
  if (impl_->global) {
    lines.push_back(fmt::format("local estimate ({} -> {}, every source but ips and range):",
                                impl_->params.node.odom_frame, impl_->params.fusion.base_link_frame));
  }
  append_report(impl_->stream, lines);
  if (impl_->global) {
    lines.push_back(fmt::format("global estimate ({} -> {}, every source):", impl_->params.fusion.map_frame,
                                impl_->params.fusion.base_link_frame));
    append_report(*impl_->global, lines);
  }
  return lines;
}

}  // namespace fusionmap::fusion
