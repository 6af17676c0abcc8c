#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <memory>

#include "app/commands.hpp"
#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/bag_measurements.hpp"
#include "fusion/rl_params.hpp"
#include "io/calibration.hpp"
#include "io/trajectory_io.hpp"

namespace fusionmap::app {

namespace {

/// ROS-style remappings FROM:=TO on the configured sources' topics.
void apply_remaps(const std::vector<std::string>& remaps, std::string node, fusion::BagFusionConfig& cfg) {
  if (node.front() != '/') node = "/" + node;
  for (const std::string& rule : remaps) {
    const std::size_t at = rule.find(":=");
    if (at == std::string::npos || at == 0 || at + 2 == rule.size()) {
      throw Error(fmt::format("fuse-bag: --remap '{}' is not of the form FROM:=TO", rule));
    }
    const std::string from = fusion::resolve_ros_name(rule.substr(0, at), node);
    const std::string to = fusion::resolve_ros_name(rule.substr(at + 2), node);
    bool used = false;
    for (auto* list : {&cfg.odometry, &cfg.imu, &cfg.pose, &cfg.twist, &cfg.ips, &cfg.range}) {
      for (fusion::BagSource& s : *list) {
        if (s.topic != from) continue;
        s.topic = to;
        used = true;
      }
    }
    if (!used) spdlog::warn("fuse-bag: --remap '{}': no source reads {}", rule, from);
  }
}

/// A source's gates for the log: one, or one per part where they differ.
std::string gates_text(const fusion::BagSource& s) {
  const char* parts[] = {"pose", "twist", "acceleration"};
  std::string out;
  for (int k = 0; k < 3; ++k) {
    if (std::isnan(s.part_rejection_threshold[k])) continue;
    out += fmt::format("{}{} gate {}", out.empty() ? "" : ", ", parts[k], s.part_rejection_threshold[k]);
  }
  return out.empty() ? fmt::format("gate {}", s.rejection_threshold) : out;
}

}  // namespace

Runner add_fuse_bag(CLI::App& app) {
  struct Opts {
    std::string bag, config, node_params, node, calibration, out = "fused_bag.tum";
    std::vector<std::string> remaps;
    bool keep_going = false;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("bag", o->bag, "ROS 1 bag (format 2.0; uncompressed, bz2 or lz4 chunks; indexed or not)")->required();
  auto* config = app.add_option("--config", o->config, "Bag fusion configuration (e.g. config/robot_localization_test2.yaml)");
  auto* params = app.add_option("--node-params", o->node_params,
                                "In place of --config: fusionmap_node's robot_localization-named parameters "
                                "(e.g. config/fusionmap_node_test2.yaml, or a roslaunch --dump-params file with --node)");
  config->excludes(params);
  params->excludes(config);
  app.add_option("--node", o->node, "With --node-params: the node whose parameters to take from a dump (/fusionmap_node)");
  app.add_option("--calibration", o->calibration,
                 "calibration.yaml whose imu.T_base_imu places IMU sources that neither the config nor the bag's "
                 "/tf_static does");
  app.add_option("--out", o->out, "Output TUM trajectory")->capture_default_str();
  app.add_option("--remap", o->remaps,
                 "FROM:=TO: read the source configured on topic FROM from the bag's topic TO, as a ROS remapping "
                 "(repeatable; names resolve as the node's would)");
  app.add_flag("--keep-going", o->keep_going, "Exit 0 even when the health checks failed");
  return [o]() {
    if (o->config.empty() == o->node_params.empty()) throw Error("fuse-bag: give --config or --node-params");
    fusion::BagFusionConfig cfg;
    if (o->config.empty()) {
      const fusion::RlParams p = fusion::read_rl_params_file(o->node_params, o->node);
      for (const auto& line : p.defaults) spdlog::info("{}: {}", o->node_params, line);
      for (const auto& line : p.warnings) spdlog::warn("{}: {}", o->node_params, line);
      cfg = p.fusion;
    } else {
      cfg = fusion::load_bag_fusion_config(o->config);
    }
    apply_remaps(o->remaps, o->node.empty() ? "/fusionmap_node" : o->node, cfg);
    if (!o->calibration.empty()) cfg.calibration_T_base_imu = read_calibration(o->calibration).T_base_imu;
    const Bag bag = read_bag(o->bag, fusion::bag_fusion_topics(cfg));
    if (bag.truncated_bytes > 0) {
      spdlog::warn("{}: the bag is cut short: its last {} bytes are not a whole record and were dropped", o->bag,
                   bag.truncated_bytes);
    }
    const fusion::BagFusionRun run = fusion::fuse_bag(bag, cfg);
    write_tum(o->out, run.filtered);
    const auto& x = run.final_state;
    spdlog::info("fused {} messages from {} ({} chunks); {} variances raised to 1e-9", run.messages, o->bag, bag.chunks,
                 run.covariance_repairs);
    if (run.ips_invalid > 0) spdlog::info("{} hedge_pos fixes flagged not valid were skipped", run.ips_invalid);
    if (run.ranges_out_of_limits > 0) {
      spdlog::info("{} Range readings outside [min_range, max_range] were skipped", run.ranges_out_of_limits);
    }
    if (run.absent_imu_parts > 0) {
      spdlog::info("{} IMU parts flagged absent (covariance[0] = -1) were not fused", run.absent_imu_parts);
    }
    for (const auto& e : run.extrinsics) {
      const Eigen::Vector3d rpy = rpy_from_quat(Eigen::Quaterniond(e.T_base_sensor.linear()));
      const Eigen::Vector3d t = e.T_base_sensor.translation();
      auto log = e.source == "identity (not found)" ? spdlog::level::warn : spdlog::level::info;
      spdlog::log(log, "  {} (frame '{}'): T_base_sensor xyz [{:.4f}, {:.4f}, {:.4f}] rpy [{:.4f}, {:.4f}, {:.4f}] from {}",
                  e.sensor, e.frame, t.x(), t.y(), t.z(), rpy.x(), rpy.y(), rpy.z(), e.source);
    }
    for (const auto& s : run.stats) {
      spdlog::info("  {:<36} accepted {:>6}  gated {:>4}  other {:>3}  too old {:>3}  duplicate {:>3}  time jump {:>3}",
                   s.name, s.accepted, s.rejected_gate, s.rejected_other, s.too_old, s.duplicate, s.time_jump);
    }
    spdlog::info("final position at t={:.3f} s: ({:.4f}, {:.4f}, {:.4f}); wrote {}", run.final_time, x[0], x[1], x[2],
                 o->out);
    if (report_health(run.health) || o->keep_going) return 0;
    spdlog::error("the filter was not healthy (see above); {} is written. Pass --keep-going to exit 0 anyway", o->out);
    return 3;
  };
}

Runner add_node_params(CLI::App& app) {
  struct Opts {
    std::string file, node;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("file", o->file, "Parameter file: the node's keys, or a dump of several nodes with --node")->required();
  app.add_option("--node", o->node, "The node whose parameters to take from a dump (e.g. /fusionmap_node)");
  return [o]() {
    const fusion::RlParams p = fusion::read_rl_params_file(o->file, o->node);
    const fusion::BagFusionConfig& c = p.fusion;
    spdlog::info("{}: the 3D filter{} at {} Hz, publishing {} -> {}{}; history {} s", o->file,
                 c.two_d_mode ? " in two_d_mode" : "", c.frequency, p.node.odom_frame, c.base_link_frame,
                 p.node.publish_tf ? " (and on /tf)" : "", c.history_length);
    const auto sources = fusion::configured_sources(c);
    for (std::size_t i = 0; i < sources.size(); ++i) {
      const fusion::BagSource& s = *sources[i].source;
      std::string vars;
      for (int k = 0; k < fusion::kRlCount; ++k) {
        if (s.config[k]) vars += std::string(vars.empty() ? "" : " ") + std::string(fusion::kRlNames[k]);
      }
      spdlog::info("  {:<28} {:<42} fuses {}{}; {}; queue {}", s.topic, fusion::source_type_names(sources[i].kind),
                   vars, s.differential ? " (differential)" : s.relative ? " (relative)" : "", gates_text(s),
                   p.node.queue_size[i]);
    }
    for (const auto& line : p.defaults) spdlog::info("  {}", line);
    for (const auto& line : p.warnings) spdlog::warn("  {}", line);
    return 0;
  };
}

}  // namespace fusionmap::app
