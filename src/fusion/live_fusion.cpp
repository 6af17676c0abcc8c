#include "fusion/live_fusion.hpp"

#include <fmt/format.h>

#include "core/angles.hpp"
#include "fusion/bag_stream.hpp"
#include "fusion/rl_params.hpp"

namespace fusionmap::fusion {

struct LiveFusion::Impl {
  explicit Impl(RlParams p) : params(std::move(p)), stream(params.fusion) {}
  RlParams params;
  BagFusionStream stream;
};

LiveFusion::LiveFusion(const YAML::Node& params, const std::string& where, const std::string& node)
    : impl_(std::make_unique<Impl>(read_rl_params(params, where, node))) {
  const NodeOptions& n = impl_->params.node;
  const auto& refs = impl_->stream.sources();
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
  impl_->stream.push(source, {data, type, definition, t_receipt});
}

void LiveFusion::add_static_transforms(const std::vector<uint8_t>& data) {
  impl_->stream.add_static_transforms(ros::decode_tf_message(data));
}

bool LiveFusion::estimate(Estimate& out) const {
  const BagFusionStream& s = impl_->stream;
  if (!s.started()) return false;
  out.t = s.time();
  for (int i = 0; i < 15; ++i) {
    out.x[i] = s.state()[i];
    for (int j = 0; j < 15; ++j) out.P[15 * i + j] = s.covariance()(i, j);
  }
  const Eigen::Quaterniond q = quat_from_rpy(out.x[3], out.x[4], out.x[5]);
  out.q_xyzw = {q.x(), q.y(), q.z(), q.w()};
  return true;
}

std::vector<std::string> LiveFusion::report() const {
  const BagFusionRun r = impl_->stream.summary();
  std::vector<std::string> lines;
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
  if (impl_->stream.started()) {
    const auto& x = impl_->stream.state();
    lines.push_back(fmt::format("final position at t={:.3f} s: ({:.4f}, {:.4f}, {:.4f})", impl_->stream.time(), x[0],
                                x[1], x[2]));
  } else {
    lines.push_back(fmt::format("the filter has not started ({} measurements held)", impl_->stream.held()));
  }
  return lines;
}

}  // namespace fusionmap::fusion
