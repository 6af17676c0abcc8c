#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "app/commands.hpp"
#include "core/angles.hpp"
#include "core/error.hpp"
#include "fusion/bag_fusion.hpp"
#include "fusion/bag_measurements.hpp"
#include "fusion/rep105.hpp"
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

/// Creates the folder a file is to be written in.
void make_parent(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
}

/// `path` with `suffix` before its extension ("fused.tum" -> "fused_odom.tum").
std::string tum_beside(const std::string& path, const std::string& suffix) {
  const std::size_t dot = path.rfind('.'), slash = path.rfind('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return path + suffix;
  return path.substr(0, dot) + suffix + path.substr(dot);
}

/// One run's counts, mountings, per-source statistics and final position.
void log_run(const fusion::BagFusionRun& run, const std::string& frame, const std::string& out) {
  spdlog::info("fused {} messages; {} variances raised to 1e-9", run.messages, run.covariance_repairs);
  if (run.ips_invalid > 0) spdlog::info("{} hedge_pos fixes flagged not valid were skipped", run.ips_invalid);
  if (run.ips_other_address > 0) {
    spdlog::info("{} hedge_pos fixes of another beacon than the source's address were skipped", run.ips_other_address);
  }
  if (run.ranges_out_of_limits > 0) {
    spdlog::info("{} Range readings outside [min_range, max_range] were skipped", run.ranges_out_of_limits);
  }
  if (run.absent_imu_parts > 0) {
    spdlog::info("{} IMU parts flagged absent (covariance[0] = -1) were not fused", run.absent_imu_parts);
  }
  if (run.differential_skipped > 0) {
    spdlog::info("{} differential messages stamped at or before the previous one were not fused",
                 run.differential_skipped);
  }
  if (run.pose_frame_unknown > 0) {
    std::string frames;
    for (const auto& f : run.pose_frames_unknown) frames += (frames.empty() ? "" : ", ") + f;
    spdlog::warn("{} pose messages in a frame /tf_static does not connect to the world frame ({}) were skipped: "
                 "fuse them in an estimate of that frame (docs/ros_node.md)",
                 run.pose_frame_unknown, frames);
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
  const auto& x = run.final_state;
  spdlog::info("final position in {} at t={:.3f} s: ({:.4f}, {:.4f}, {:.4f}); wrote {}", frame, run.final_time, x[0],
               x[1], x[2], out);
}

}  // namespace

Runner add_fuse_bag(CLI::App& app) {
  struct Opts {
    std::string bag, config, node_params, node, calibration, out = "fused_bag.tum", odom_out;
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
  app.add_option("--out", o->out,
                 "Output TUM trajectory: base_link in the world frame; with absolute sources (ips, range), in "
                 "map_frame (REP-105's map -> base_link)")
      ->capture_default_str();
  app.add_option("--odom-out", o->odom_out,
                 "With absolute sources: the continuous odom -> base_link trajectory (default: --out's name + _odom)");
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
    spdlog::info("read {} ({} chunks)", o->bag, bag.chunks);
    make_parent(o->out);
    if (!fusion::splits_rep105(cfg)) {
      const fusion::BagFusionRun run = fusion::fuse_bag(bag, cfg);
      write_tum(o->out, run.filtered);
      log_run(run, cfg.world_frame, o->out);
      if (report_health(run.health) || o->keep_going) return 0;
      spdlog::error("the filter was not healthy (see above); {} is written. Pass --keep-going to exit 0 anyway", o->out);
      return 3;
    }
    // REP-105: the absolute sources correct map -> odom, never odom -> base_link.
    const fusion::Rep105Run run = fusion::fuse_bag_rep105(bag, cfg);
    const std::string odom_out = o->odom_out.empty() ? tum_beside(o->out, "_odom") : o->odom_out;
    make_parent(odom_out);
    write_tum(o->out, run.global.filtered);
    write_tum(odom_out, run.local.filtered);
    spdlog::info("local estimate (every source but ips and range; {} -> {}):", cfg.world_frame, cfg.base_link_frame);
    log_run(run.local, cfg.world_frame, odom_out);
    spdlog::info("global estimate (every source; {} -> {}):", cfg.map_frame, cfg.base_link_frame);
    log_run(run.global, cfg.map_frame, o->out);
    const auto& s = run.odom_steps;
    spdlog::info("REP-105: {} -> {} continuous: largest step between outputs {:.4f} m (t={:.3f} s), {:.4f} rad; "
                 "{} -> {} at {} outputs",
                 cfg.world_frame, cfg.base_link_frame, s.largest_m, s.at_t, s.largest_rad, cfg.map_frame,
                 cfg.world_frame, run.map_to_odom.size());
    if (!run.map_to_odom.empty()) {
      const auto& last = run.map_to_odom.back();
      spdlog::info("  final {} -> {}: ({:.4f}, {:.4f}) m, yaw {:.4f} rad", cfg.map_frame, cfg.world_frame, last.p.x(),
                   last.p.y(), yaw_from_quat(last.q));
    }
    const bool healthy_local = report_health(run.local.health), healthy_global = report_health(run.global.health);
    if ((healthy_local && healthy_global) || o->keep_going) return 0;
    spdlog::error("a filter was not healthy (see above); {} and {} are written. Pass --keep-going to exit 0 anyway",
                  o->out, odom_out);
    return 3;
  };
}

}  // namespace fusionmap::app
